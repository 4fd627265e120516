//! CPU vs GPU twin parity: every kernel, bit for bit (on the software Vulkan driver in CI).

mod common;

use dispersion::engine::cpu::CpuBackend;
use dispersion::kernels::Kernel;
use dispersion::kernels::common::KernelParams;
use dispersion::kernels::energy_sink::{EnergySinkConsts, EnergySinkKernel, FORM_GROUPS};
use dispersion::sampling::dist::Distribution as D;

fn groups_kernel() -> EnergySinkKernel {
    let dists = [
        D::Uniform { min: 0.3, max: 2.0 },
        D::TruncatedNormal {
            mean: 0.8,
            sd: 0.1,
            min: 0.05,
            max: f64::INFINITY,
        },
        D::Uniform {
            min: 0.05,
            max: 0.95,
        },
        D::Normal { mean: 0.0, sd: 1.5 },
        D::LogNormal {
            mu: 0.0,
            sigma: 1.0,
        },
        D::Triangular {
            min: 0.0,
            mode: 0.5,
            max: 5.0,
        },
        D::Uniform { min: 0.0, max: 1.0 },
        D::Fixed(2.0),
        // 6 to 8 sd above the mean: the far tail of the inverse normal CDF (p' < 1e-9).
        D::TruncatedNormal {
            mean: 0.0,
            sd: 0.01,
            min: 0.06,
            max: 0.08,
        },
    ];
    EnergySinkKernel::new(
        KernelParams::new([7, 9], 0),
        EnergySinkConsts {
            form: FORM_GROUPS,
            t0: 100.0,
            t_max: 50.0,
            allow_r: 0,
        },
        dists
            .iter()
            .enumerate()
            .map(|(i, d)| d.descriptor(i as u32))
            .collect(),
    )
}

/// The lane fast path equals the per-sample twin on every lane path of this CPU, with a partial
/// last block.
#[test]
fn energy_sink_lanes_equal_the_scalar_twin_on_every_lane_path() {
    for k in [groups_kernel(), common::physical_sink()] {
        let (n, w) = (3000, k.record_words());
        let mut scalar = vec![0u32; n * w];
        for (i, r) in scalar.chunks_exact_mut(w).enumerate() {
            k.eval_cpu(5 + i as u64, r);
        }
        common::on_every_isa(|isa| {
            let mut lanes = vec![0u32; n * w];
            CpuBackend::new(Some(1)).eval(&k, 5, n as u64, &mut lanes);
            if let Some(d) = common::first_difference(&lanes, &scalar, w) {
                panic!("{}: lanes vs scalar: {d}", isa.name());
            }
        });
    }
}

#[test]
fn energy_sink_groups_bit_identical() {
    common::twin_parity(&groups_kernel(), 3, 20_000, &[]);
}

#[test]
fn energy_sink_physical_bit_identical() {
    common::twin_parity(&common::physical_sink(), 3, 20_000, &[]);
}

#[test]
fn energy_sink_degenerate_rows_bit_identical() {
    // Rows that produce infinities and NaN (omega = 0 divides by zero, NaN and inf inputs):
    // every NaN must come out as the one canonical pattern on both backends.
    let rows: [[f32; 9]; 5] = [
        [0.9, 0.8, 0.6, 0.0, 0.0, 0.0, 0.8, 1.0, 0.0],
        [0.9, 0.8, 0.6, 0.0, 3.0, 3.75, 0.0, 0.0, 0.0],
        [0.9, 0.8, 0.6, 0.0, f32::NAN, 3.75, 0.0, 1.0, 0.0],
        [0.9, 0.8, 0.6, f32::INFINITY, 3.0, 3.75, 0.0, 1.0, 0.0],
        [-0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ];
    let k = EnergySinkKernel::batch(
        EnergySinkConsts {
            form: FORM_GROUPS,
            t0: 10.0,
            t_max: 5.0,
            allow_r: 0,
        },
        9,
        rows.iter().flatten().copied().collect(),
    );
    let w = k.record_words();
    let mut c = vec![0u32; rows.len() * w];
    CpuBackend::new(None).eval(&k, 0, rows.len() as u64, &mut c);
    for (i, v) in c.iter().enumerate() {
        let x = f32::from_bits(*v);
        assert!(
            !x.is_nan() || *v == 0x7fc0_0000 || i % w < 9,
            "non-canonical NaN {v:#x} at word {}",
            i % w
        );
    }
    common::twin_parity(&k, 0, rows.len() as u64, &[]);
}
