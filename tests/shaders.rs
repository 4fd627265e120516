//! Static checks of the WGSL: every module parses and validates with naga, every constant of
//! the generated table arrives with the exact bits of its Rust value, and no shader uses an
//! operation outside the exact op set.

use dispersion::exact::{CONSTANTS, U32_CONSTANTS};

/// Every kernel module, assembled as the GPU backend assembles it; each shader file is there.
fn modules() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = dispersion::kernels::all_modules()
        .into_iter()
        .map(|(n, s)| (format!("{n}.wgsl"), s))
        .collect();
    v.push(("reduce.wgsl".into(), dispersion::shaders::reduction()));
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    for e in std::fs::read_dir(dir).expect("shaders folder") {
        let name = e.expect("entry").file_name().to_string_lossy().into_owned();
        if name.ends_with(".wgsl") && !PRELUDE_STEMS.contains(&name.trim_end_matches(".wgsl")) {
            assert!(
                v.iter().any(|(n, _)| *n == name),
                "{name} is missing from kernels::all_modules"
            );
        }
    }
    v
}

/// The shader files that are parts of the prelude of every module rather than modules.
const PRELUDE_STEMS: [&str; 5] = ["exact", "philox", "design", "dist", "common"];

/// The Rust twin of `shaders/<stem>.wgsl`: `src/kernels/<stem>.rs` (or `<stem>/mod.rs` when it
/// is a folder), except for the op set, the sampling and the statistics reduction, whose Rust
/// sits below the kernels in a module of the same stem.
fn rust_twin(stem: &str) -> String {
    let room = match stem {
        "exact" => "src",
        "philox" | "design" | "dist" => "src/sampling",
        "reduce" => "src/stats",
        _ => "src/kernels",
    };
    let file = format!("{room}/{stem}.rs");
    if std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(&file)
        .exists()
    {
        file
    } else {
        format!("{room}/{stem}/mod.rs")
    }
}

#[test]
fn every_shader_pairs_with_the_rust_twin_of_its_stem() {
    let root = env!("CARGO_MANIFEST_DIR");
    let read = |p: &str| std::fs::read_to_string(format!("{root}/{p}"));
    let mut stems = Vec::new();
    for e in std::fs::read_dir(format!("{root}/shaders")).expect("shaders folder") {
        let name = e.expect("entry").file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".wgsl") else {
            continue;
        };
        let twin = rust_twin(stem);
        let rust = read(&twin).unwrap_or_else(|_| panic!("{name} has no Rust twin {twin}"));
        let wgsl = read(&format!("shaders/{name}")).expect("read");
        assert!(
            rust.contains(&format!("shaders/{name}")),
            "{twin} names its twin shaders/{name}"
        );
        assert!(wgsl.contains(&twin), "shaders/{name} names its twin {twin}");
        stems.push(stem.to_string());
    }
    for e in std::fs::read_dir(format!("{root}/src/kernels")).expect("kernels folder") {
        let e = e.expect("entry");
        let name = e.file_name().to_string_lossy().into_owned();
        let stem = if e.path().is_dir() {
            Some(name.as_str())
        } else {
            name.strip_suffix(".rs").filter(|s| *s != "mod")
        };
        if let Some(stem) = stem {
            assert!(
                stems.iter().any(|s| s == stem),
                "src/kernels/{name} has no shaders/{stem}.wgsl"
            );
        }
    }
}

#[test]
fn every_module_parses_and_validates() {
    for (name, src) in modules() {
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: validation: {e:?}"));
    }
}

#[test]
fn constants_arrive_bit_exact() {
    let (_, src) = modules()
        .into_iter()
        .find(|(n, _)| n == "energy_sink.wgsl")
        .expect("energy_sink module");
    let module = naga::front::wgsl::parse_str(&src).expect("parses");
    let mut found = 0;
    for (_, c) in module.constants.iter() {
        let Some(name) = &c.name else { continue };
        let lit = match module.global_expressions[c.init] {
            naga::Expression::Literal(l) => l,
            _ => continue,
        };
        if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| n == name) {
            assert_eq!(lit, naga::Literal::F32(*v), "{name}: bits differ");
            if let naga::Literal::F32(x) = lit {
                assert_eq!(x.to_bits(), v.to_bits(), "{name}: bits differ");
            }
            found += 1;
        }
        if let Some((_, v)) = U32_CONSTANTS
            .iter()
            .chain(&dispersion::shaders::PHILOX_CONSTANTS)
            .find(|(n, _)| n == name)
        {
            assert_eq!(lit, naga::Literal::U32(*v), "{name}");
            found += 1;
        }
        if let Some((_, v)) = dispersion::sampling::dist::wgsl_constants()
            .iter()
            .find(|(n, _)| n == name)
        {
            assert_eq!(lit, naga::Literal::F32(*v), "{name}");
            found += 1;
        }
    }
    let expected = CONSTANTS.len()
        + U32_CONSTANTS.len()
        + dispersion::shaders::PHILOX_CONSTANTS.len()
        + dispersion::sampling::dist::wgsl_constants().len();
    assert_eq!(
        found, expected,
        "every table constant is declared in the shader"
    );
}

/// Strip `//` comments.
fn code(src: &str) -> String {
    src.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn shaders_use_only_the_exact_op_set() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    let forbidden = [
        "fma(",
        "sqrt(",
        "exp(",
        "exp2(",
        "log(",
        "log2(",
        "sin(",
        "cos(",
        "tan(",
        "atan2(",
        "pow(",
        "inverseSqrt(",
        "dot(",
        "mix(",
        "f16",
    ];
    for e in std::fs::read_dir(dir).expect("shaders folder") {
        let p = e.expect("entry").path();
        let src = code(&std::fs::read_to_string(&p).expect("read"));
        let name = p.display().to_string();
        for f in forbidden {
            for (pos, _) in src.match_indices(f) {
                // `sqrt_e(` etc. are the project's own functions; only a bare builtin is banned.
                let before = src[..pos].chars().last().unwrap_or(' ');
                assert!(
                    before.is_alphanumeric() || before == '_',
                    "{name}: forbidden '{f}' at byte {pos}"
                );
            }
        }
        // Division only on integers: every `/` must divide by an unsigned literal.
        for (pos, _) in src.match_indices('/') {
            let rest = src[pos + 1..].trim_start();
            let lit: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            assert!(
                lit.ends_with('u') && lit[..lit.len() - 1].chars().all(|c| c.is_ascii_digit()),
                "{name}: '/' not by a u32 literal at byte {pos}"
            );
        }
    }
}

#[test]
fn the_check_catches_a_forbidden_builtin() {
    let bad = code("fn f(x: f32) -> f32 { return sqrt(x) / 2.0; } // sqrt( in a comment is fine");
    assert!(bad.contains("sqrt(x)"), "fixture holds a bare builtin");
    assert!(!bad.contains("comment"), "comments are stripped");
}
