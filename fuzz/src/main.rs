//! `phsv-fuzz [TARGET|all] [--runs N] [--seed S] [--bound-ms MS] [--save DIR] [--list]`
//! (`--explain FILE`: the parameter set a saved `model` input draws): the long
//! fuzzing campaign of the readers (see the crate docs). Prints one line per target and
//! saves every failing input under DIR (default `target/fuzz-failures`); exits 1 on a
//! panic, a slow input or a wrong result.
use std::time::Duration;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut which = "all".to_string();
    let (mut runs, mut seed, mut bound_ms) = (100_000u64, 1u64, 2000u64);
    let mut save = std::path::PathBuf::from("target/fuzz-failures");
    let mut list = false;
    let number = |flag: &str, v: Option<String>| -> u64 {
        v.as_deref()
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|x| x.is_finite() && *x >= 0.0 && *x <= 1e12)
            .map(|x| x as u64)
            .unwrap_or_else(|| {
                eprintln!("{flag} needs a whole number in [0, 1e12]");
                std::process::exit(2)
            })
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = number("--runs", args.next()),
            "--seed" => seed = number("--seed", args.next()),
            "--bound-ms" => bound_ms = number("--bound-ms", args.next()),
            "--list" => list = true,
            "--explain" => {
                // The parameter set a `model` input draws (`phsv step --set ...` replays it).
                let path = args.next().unwrap_or_default();
                match std::fs::read(&path) {
                    Ok(bytes) => {
                        for o in phsv_fuzz::model::overrides(&bytes) {
                            print!(" --set {o}");
                        }
                        println!();
                        return;
                    }
                    Err(e) => {
                        eprintln!("--explain {path}: {e}");
                        std::process::exit(2)
                    }
                }
            }
            "--save" => save = args.next().map(Into::into).unwrap_or(save),
            "-h" | "--help" => {
                println!(
                    "phsv-fuzz [TARGET|all] [--runs N] [--seed S] [--bound-ms MS] [--save DIR] [--list] [--explain FILE]\ntargets:"
                );
                for t in phsv_fuzz::targets::all() {
                    println!("  {:14} {}", t.name, t.about);
                }
                return;
            }
            t => which = t.to_string(),
        }
    }
    let targets: Vec<_> = phsv_fuzz::targets::all()
        .into_iter()
        .filter(|t| which == "all" || t.name == which)
        .collect();
    if targets.is_empty() {
        eprintln!("no target `{which}` (phsv-fuzz --help lists them)");
        std::process::exit(2);
    }
    let mut failed = false;
    for t in &targets {
        let r = phsv_fuzz::run(t, runs, seed, Duration::from_millis(bound_ms), |k| {
            if k.is_multiple_of(100_000) && k > 0 {
                eprintln!("  {}: {k} inputs", t.name);
            }
        });
        println!(
            "{:14} {:>9} inputs in {:7.1} s: {} accepted, {} distinct refusals, corpus {}, slowest {:.1} ms; {} panics, {} wrong, {} slow",
            t.name,
            r.runs,
            r.elapsed.as_secs_f64(),
            r.accepted,
            r.refusals.len(),
            r.corpus,
            r.slowest.as_secs_f64() * 1e3,
            r.panics.len(),
            r.wrong.len(),
            r.slow.len()
        );
        if list {
            for (sig, n) in &r.refusals {
                println!("  {n:>9}  {sig}");
            }
        }
        let bad = r
            .panics
            .iter()
            .map(|(m, i)| ("panic", m.clone(), i))
            .chain(r.wrong.iter().map(|(m, i)| ("wrong", m.clone(), i)))
            .chain(
                r.slow
                    .iter()
                    .map(|(d, i)| ("slow", format!("{:.0} ms", d.as_secs_f64() * 1e3), i)),
            );
        for (k, (kind, msg, input)) in bad.enumerate() {
            failed = true;
            let _ = std::fs::create_dir_all(&save);
            let path = save.join(format!("{}-{kind}-{k}", t.name));
            let _ = std::fs::write(&path, input);
            println!("  {kind}: {msg} (input saved as {})", path.display());
        }
    }
    if failed {
        std::process::exit(1);
    }
}
