// Shared by the build scripts of the crates whose tests call Python (included with
// `include!`): finds which of the optional Python modules the interoperability tests use
// are importable by `python3`, so that those tests are compiled as normal tests where the
// modules are there and as *ignored, with the reason shown*, where they are not (never
// passed without running). Nothing here is needed to build: a machine without Python
// builds the same crate, with those tests ignored.
//
// Re-runs when the Python environment's package folders change (a `pip install` there),
// or when `PHSV_PYTHON` (the interpreter to use, default `python3`) changes.

/// Sets `cfg(NAME)` for each `(NAME, "mod1, mod2")` whose modules import.
fn probe_python(wanted: &[(&str, &str)]) {
    use std::process::Command;
    println!("cargo::rerun-if-env-changed=PHSV_PYTHON");
    for (cfg, _) in wanted {
        println!("cargo::rustc-check-cfg=cfg({cfg})");
    }
    let python = std::env::var("PHSV_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let run = |code: &str| {
        Command::new(&python)
            .args(["-c", code])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let Some(dirs) = run(
        "import site, sysconfig\n\
         p = sysconfig.get_paths()\n\
         print(p['purelib']); print(p['platlib']); print(site.getusersitepackages())",
    ) else {
        return;
    };
    for d in dirs.lines().filter(|d| std::path::Path::new(d).is_dir()) {
        println!("cargo::rerun-if-changed={d}");
    }
    println!("cargo::rustc-env=PHSV_PYTHON_FOUND={python}");
    for (cfg, modules) in wanted {
        if run(&format!("import {modules}")).is_some() {
            println!("cargo::rustc-cfg={cfg}");
        }
    }
}
