//! The `examples/hb_*.toml` configs parse (their `[model]`, `[[excitations]]` and the
//! `harmonic_balance` params table) and run through the library (`run_speeds` for a list of
//! speeds).

use serde::Deserialize;
use whirl_core::{Excitation, ModelConfig};
use whirl_solvers::harmonic_balance::{run, run_speeds, HarmonicBalanceParams};

#[derive(Deserialize)]
struct Config {
    model: Box<dyn ModelConfig>,
    #[serde(default)]
    excitations: Vec<Box<dyn Excitation>>,
    analyses: Vec<toml::Table>,
}

fn examples() -> Vec<std::path::PathBuf> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with("hb_") && n.ends_with(".toml")
        })
        .collect();
    v.sort();
    v
}

fn hb_params(t: &toml::Table) -> Option<(String, HarmonicBalanceParams)> {
    if t.get("type")?.as_str()? != "harmonic_balance" {
        return None;
    }
    let mut t = t.clone();
    let name = t.remove("name")?.as_str()?.to_string();
    t.remove("type");
    Some((name, t.try_into().expect("harmonic_balance params parse")))
}

#[test]
fn examples_parse_and_run() {
    let _ = whirl_models::BaseHarmonic::omega; // link the model plugins
    let files = examples();
    assert!(files.len() >= 6, "{files:?}");
    for f in files {
        let src = std::fs::read_to_string(&f).unwrap();
        let c: Config = toml::from_str(&src).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let model = c.model.build(&c.excitations).unwrap();
        let analyses: Vec<_> = c.analyses.iter().filter_map(hb_params).collect();
        assert_eq!(analyses.len(), 1, "{}", f.display());
        for (name, p) in analyses {
            p.validate().unwrap();
            let start = std::time::Instant::now();
            let sols = if p.speeds_rpm.is_some() {
                run_speeds(model.as_ref(), Some(c.model.as_ref()), &p, &|| {})
            } else {
                run(model.as_ref(), Some(c.model.as_ref()), &p).map(|s| vec![s])
            }
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            for s in sols {
                println!(
                    "{}: {name}: {} points, {} turning points, {:.3} s",
                    f.file_name().unwrap().to_string_lossy(),
                    s.points.len(),
                    s.turning_points.len(),
                    start.elapsed().as_secs_f64()
                );
                assert!(s.complete);
                assert_eq!(s.csv().rows.len(), s.points.len());
            }
        }
    }
}

/// A misspelt field in the params table is named.
#[test]
fn misspelt_param_named() {
    let t: toml::Table =
        toml::from_str("name = \"a\"\ntype = \"harmonic_balance\"\nharmonic = 3").unwrap();
    let mut t2 = t.clone();
    t2.remove("name");
    t2.remove("type");
    let e = t2
        .try_into::<HarmonicBalanceParams>()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("harmonic"), "{e}");
}
