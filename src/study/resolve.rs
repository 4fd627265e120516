//! The resolved study: every default filled in, as TOML, and the part of it that decides the
//! results (hashed as `study_hash`).

use super::Study;
use super::distributions::dist_value;
use crate::engine::BackendChoice;

impl Study {
    /// The study with every default filled in, as TOML (written next to the outputs).
    pub fn resolved_toml(&self) -> String {
        let body = toml::to_string(&self.resolved_table()).unwrap_or_default();
        // [inputs] is written in key order; the slots are the model's fixed order.
        let slots: Vec<&str> = self.inputs.iter().map(|i| i.name).collect();
        format!(
            "# Resolved study: every default filled in. Input slots (Philox words) are fixed by the\n# model, whatever the order in the file: {}.\n{body}",
            slots.join(", ")
        )
    }

    /// The resolved study without what cannot change a result: the name, the backend (CPU and
    /// GPU give the same bits) and `outputs.samples_csv`; the threads and the output folder are
    /// not in it at all. `study_hash` is taken of this text, so that equal hashes mean equal
    /// results.
    pub fn results_toml(&self) -> String {
        let mut root = self.resolved_table();
        root.remove("name");
        root.remove("backend");
        if let Some(toml::Value::Table(out)) = root.get_mut("outputs") {
            out.remove("samples_csv");
        }
        toml::to_string(&root).unwrap_or_default()
    }

    fn resolved_table(&self) -> toml::Table {
        let mut root = toml::Table::new();
        root.insert("name".into(), self.name.clone().into());
        root.insert("model".into(), self.model.name().into());
        root.insert("samples".into(), (self.samples as i64).into());
        root.insert("seed".into(), (self.seed as i64).into());
        let backend = match self.backend {
            BackendChoice::Auto => "auto",
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        };
        root.insert("backend".into(), backend.into());
        let mut inputs = toml::Table::new();
        for i in &self.inputs {
            inputs.insert(i.name.into(), dist_value(&i.dist));
        }
        root.insert("inputs".into(), inputs.into());
        if let Some(c) = &self.correlation {
            root.insert("correlation".into(), c.to_toml(&self.inputs).into());
        }
        // Written only when not the default, so that a Monte Carlo study keeps its hash.
        if self.design != crate::sampling::design::Design::Mc {
            root.insert("design".into(), self.design.name().into());
        }
        if self.replicates > 1 {
            root.insert("replicates".into(), i64::from(self.replicates).into());
        }
        if let Some(p) = &self.penetration {
            let (ls, opts) = super::penetration::to_toml(p);
            root.insert("limit_state".into(), ls.into());
            root.insert("options".into(), opts.into());
        } else {
            root.insert(
                "limit_state".into(),
                self.limit_state.to_toml(self.model).into(),
            );
        }
        if let Some(o) = &self.sim_options {
            let mut opts = toml::Table::new();
            opts.insert("integrator".into(), o.integrator.name().into());
            opts.insert("rhs_budget".into(), (o.rhs_budget as i64).into());
            opts.insert("xi0".into(), o.xi0.into());
            root.insert("options".into(), opts.into());
        }
        if let Some(s) = &self.stopping {
            root.insert("stopping".into(), s.to_toml().into());
        }
        // Written only when not the default, so that a Monte Carlo study keeps its hash.
        if self.method.method != super::Method::Mc {
            let (name, options) = self.method.to_toml();
            root.insert("method".into(), name.into());
            root.insert("method_options".into(), options.into());
        }
        let mut out = toml::Table::new();
        out.insert("samples_csv".into(), self.samples_csv.into());
        let stats: Vec<toml::Value> = self.statistics.iter().map(|s| s.clone().into()).collect();
        out.insert("statistics".into(), stats.into());
        root.insert("outputs".into(), out.into());
        root
    }
}
