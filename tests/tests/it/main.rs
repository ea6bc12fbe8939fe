//! The one integration-test binary of idcfd. Modules by subject; each test names what must hold.

mod airships;
mod bad_inputs;
mod cli;
mod detection;
mod determinism;
mod kernel;
mod lanes;
mod reliability;
mod samplers;
mod trace;

/// Snapshot settings shared by every module: reviewed outputs live in `golden/`.
#[macro_export]
macro_rules! golden {
    ($name:expr, $value:expr) => {
        insta::with_settings!({ snapshot_path => "../../../golden", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}
