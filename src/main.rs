//! `fiberpencil`: the command line (src/cli/).

fn main() -> std::process::ExitCode {
    fiberpencil::cli::main()
}
