//! The one integration-test binary of idcfd. Modules by subject; each test names what must hold.

mod airships;
mod bad_inputs;
mod campaign;
mod cli;
mod detection;
mod determinism;
mod draws;
mod kernel;
mod lanes;
mod mission;
mod plot_summary;
mod reliability;
mod samplers;
mod structure;
mod sweep;
mod trace;

/// `idcfd ARGS…` through its entry point: (exit code, stdout, stderr).
pub fn idcfd(args: &[&str]) -> (i32, String, String) {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let argv = std::iter::once("idcfd").chain(args.iter().copied());
    let code = tools::main_with(argv, &mut out, &mut err);
    (code, String::from_utf8(out).unwrap(), String::from_utf8(err).unwrap())
}

/// Snapshot settings shared by every module: reviewed outputs live in `golden/`.
#[macro_export]
macro_rules! golden {
    ($name:expr, $value:expr) => {
        insta::with_settings!({ snapshot_path => "../../../golden", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}
