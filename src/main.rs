//! The `gaitopt` binary.
use clap::Parser;
use std::io::IsTerminal;

fn main() {
    // colour only on a terminal, and never with NO_COLOR set (no-color.org)
    let ansi = std::io::stderr().is_terminal()
        && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .with_ansi(ansi)
        .init();
    let cli = gaitopt_cli::Cli::parse();
    std::process::exit(gaitopt_cli::run(cli));
}
