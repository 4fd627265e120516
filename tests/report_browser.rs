//! The reliability report in a real browser: a report of each shipped study and of a merged
//! 3-shard run is opened in headless Chromium, which must load it with no console error; every
//! figure must hold a drawn SVG, the DOM must hold the summary's numbers, and a full-page
//! screenshot is taken (kept in target/report-screenshots/ to look at). Skipped with a message
//! where Chromium is not installed, required in CI (`DISPERSION_BROWSER_TESTS=require`).

mod common;

use common::{dispersion, run_shipped};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Chromium's command, if installed; panics where CI requires it and it is missing.
fn chromium() -> Option<&'static str> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    if found.is_none() {
        assert!(
            std::env::var("DISPERSION_BROWSER_TESTS").as_deref() != Ok("require"),
            "DISPERSION_BROWSER_TESTS=require but no chromium is installed"
        );
        eprintln!("skipped: no chromium installed (apt-get install chromium)");
    }
    found
}

fn headless(browser: &str, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        // Containers give /dev/shm a few MB, too little for the renderer.
        "--disable-dev-shm-usage",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// Run headless Chromium on `html` with `args`, which must succeed.
fn chromium_on(browser: &str, html: &Path, profile: &Path, args: &[&str]) -> std::process::Output {
    let o = headless(browser, profile)
        .args(args)
        .arg(format!("file://{}", html.display()))
        .output()
        .expect("chromium starts");
    assert!(
        o.status.success(),
        "chromium: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Open `html`: its DOM after loading, and Chromium's console messages that report an error.
fn open(browser: &str, html: &Path, profile: &Path) -> (String, Vec<String>) {
    let o = chromium_on(browser, html, profile, &["--dump-dom"]);
    let errors = String::from_utf8_lossy(&o.stderr)
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Failed to load resource"))
        .map(String::from)
        .collect();
    (String::from_utf8_lossy(&o.stdout).into_owned(), errors)
}

fn screenshot(browser: &str, html: &Path, png: &Path, profile: &Path) {
    let shot = format!("--screenshot={}", png.display());
    chromium_on(
        browser,
        html,
        profile,
        &[&shot, "--window-size=1280,9000", "--hide-scrollbars"],
    );
    let bytes = std::fs::read(png).expect("the screenshot is written");
    assert!(
        bytes.starts_with(b"\x89PNG") && bytes.len() > 50_000,
        "{}: a PNG of a drawn page ({} bytes)",
        png.display(),
        bytes.len()
    );
}

/// Every `<figure>` of the DOM holds an SVG with drawn content.
fn check_figures(dom: &str, name: &str) -> usize {
    let figures: Vec<&str> = dom.split("<figure").skip(1).collect();
    assert!(!figures.is_empty(), "{name}: the report has figures");
    for (i, f) in figures.iter().enumerate() {
        let f = &f[..f.find("</figure>").expect("a closed figure")];
        let shapes = f.matches("<polygon").count() + f.matches("<polyline").count();
        assert!(f.contains("<svg"), "{name}: figure {i} holds an SVG");
        assert!(
            shapes >= 1,
            "{name}: figure {i} draws its data ({shapes} shapes)"
        );
        assert!(
            f.contains("<desc>"),
            "{name}: figure {i} has a text alternative"
        );
    }
    figures.len()
}

/// The DOM holds each limit state's estimate and Wilson interval, and each output's mean, at
/// full precision (`data-value`), equal to summary.json's.
fn check_numbers(dom: &str, dir: &Path, name: &str) {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let s: serde_json::Value = serde_json::from_str(&text).expect("summary.json parses");
    let values: Vec<f64> = dom
        .split("data-value=\"")
        .skip(1)
        .filter_map(|t| t.split('"').next()?.parse().ok())
        .collect();
    let has = |v: f64, what: &str| {
        assert!(
            values.contains(&v),
            "{name}: the report shows {what} = {v:?} of summary.json"
        );
    };
    for ls in s["limit_states"].as_array().expect("limit_states") {
        let id = ls["id"].as_str().expect("id");
        has(
            ls["p_hat"].as_f64().expect("p_hat"),
            &format!("p_hat of {id}"),
        );
        has(ls["n"].as_f64().expect("n"), &format!("n of {id}"));
        if s["design"]["binomial_intervals"].as_bool() == Some(true) {
            for k in 0..2 {
                has(
                    ls["wilson95"][k].as_f64().expect("wilson"),
                    &format!("Wilson bound of {id}"),
                );
            }
            has(
                ls["upper95"].as_f64().expect("upper95"),
                &format!("upper bound of {id}"),
            );
        }
    }
    for o in s["outputs"].as_array().expect("outputs") {
        if o["moments_reliable"].as_bool() == Some(true) {
            has(
                o["mean"].as_f64().expect("mean"),
                &format!("mean of {}", o["name"]),
            );
        }
    }
}

fn check_report(browser: &str, dir: &Path, name: &str, shots: &Path) {
    let html = dir.join("report.html");
    let page = std::fs::read_to_string(&html).expect("report.html");
    for external in [
        "src=\"http",
        "href=\"http",
        "<script",
        "<link",
        "@import",
        "url(http",
    ] {
        assert!(
            !page.contains(external),
            "{name}: self-contained ({external})"
        );
    }
    let profile = tempfile::tempdir().expect("tempdir");
    let (dom, errors) = open(browser, &html, profile.path());
    assert!(errors.is_empty(), "{name}: console errors {errors:?}");
    let figures = check_figures(&dom, name);
    check_numbers(&dom, dir, name);
    assert!(dir.join("report.md").exists(), "{name}: report.md");
    let md = std::fs::read_to_string(dir.join("report.md")).expect("report.md");
    assert_eq!(
        md.matches("](report_figures/").count(),
        figures,
        "{name}: report.md shows each figure"
    );
    screenshot(
        browser,
        &html,
        &shots.join(format!("{name}.png")),
        profile.path(),
    );
}

fn shots() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("../report-screenshots");
    std::fs::create_dir_all(&d).expect("screenshot folder");
    d
}

#[test]
fn a_report_of_each_study_model_renders_in_chromium() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    for (study, samples) in [
        ("dualspin_default", "200000"),
        ("dualspin_linear", "100000"),
        ("penetration_steel_2024", "100000"),
        ("dualspin_sim", "2048"),
    ] {
        let out = dir.path().join(study);
        run_shipped(
            study,
            &out,
            &["--samples", samples, "--samples-csv", "false"],
        );
        check_report(browser, &out, study, &shots());
    }
}

#[test]
fn a_merged_run_and_its_shards_report_in_chromium() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let mut shards = Vec::new();
    for k in 0..3 {
        let out = dir.path().join(format!("shard{k}"));
        let o = dispersion(&[
            "run",
            "--samples",
            "400000",
            "--backend",
            "cpu",
            "--shard",
            &format!("{k}/3"),
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert!(
            o.status.success(),
            "shard {k}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let page = std::fs::read_to_string(out.join("report.html")).expect("a shard's report");
        assert!(
            page.contains("id=\"partial\""),
            "a shard's report says it is a part"
        );
        shards.push(out.to_str().expect("utf8").to_string());
    }
    let merged = dir.path().join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().expect("utf8")]);
    let o = dispersion(&args);
    assert!(
        o.status.success(),
        "merge: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    check_report(browser, &merged, "merged_3_shards", &shots());
    let page = std::fs::read_to_string(merged.join("report.html")).expect("report");
    assert!(
        !page.contains("id=\"partial\""),
        "the merged run is whole: no banner"
    );
    // `dispersion report` rebuilds the same tables from the folder.
    let rebuilt = dir.path().join("rebuilt.html");
    let o = dispersion(&[
        "report",
        merged.to_str().expect("utf8"),
        "--out",
        rebuilt.to_str().expect("utf8"),
    ]);
    assert!(
        o.status.success(),
        "report: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let again = std::fs::read_to_string(&rebuilt).expect("rebuilt report");
    assert_eq!(again, page, "the rebuilt report is the one the merge wrote");
}
