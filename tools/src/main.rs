//! The `idcfd` binary: parses the command line and maps every outcome to an exit code.

fn main() {
    let mut out = std::io::stdout().lock();
    let mut err = std::io::stderr().lock();
    let code = tools::main_with(std::env::args_os(), &mut out, &mut err);
    std::process::exit(code);
}
