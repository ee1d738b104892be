//! `fiberpencil`: the command line (src/cli.rs).

fn main() -> std::process::ExitCode {
    fiberpencil::cli::main()
}
