//! The `gaitopt` binary.
use clap::Parser;

fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = gaitopt::cli::Cli::parse();
    std::process::exit(gaitopt::cli::run(cli));
}
