//! The `samplekit` binary: [`samplekit_cli::run`] on the process's arguments.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(samplekit_cli::run(std::env::args_os()))
}
