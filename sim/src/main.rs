//! The `grains` command: parses, sets up tracing, dispatches, maps the outcome to an exit code
//! (0 completed, 1 failed, 2 bad input, 3 unstable, 130 interrupted; STYLE §2.9).

mod cli;
mod cmd;
mod peers;
mod plot;
mod runner;
mod scenes;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(cli.log.level()));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    // The command runs on a worker of the pool, so the step's parallel passes split from
    // there instead of each being handed over from this thread and waited for (a wake-up of
    // this thread per pass: `grains --threads 1 run shear-smooth --steps 3000` took 2.0 s that
    // way and 0.9-1.1 s this way).
    let t = cli.threads.unwrap_or(0);
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: --threads {t}: {e}");
            return ExitCode::from(2);
        }
    };
    let res = pool.install(|| match cli.command {
        cli::Command::Run(a) => cmd::run::exec(a),
        cli::Command::Collide(a) => cmd::collide::exec(a),
        cli::Command::Effects(a) => cmd::effects::exec(a),
        cli::Command::Scene(a) => cmd::scene::exec(a),
        cli::Command::Resume(a) => cmd::resume::exec(a),
        cli::Command::Echo(a) => cmd::echo::exec(a),
        cli::Command::Topics(a) => cmd::topics::exec(a),
        cli::Command::Validate(a) => cmd::validate::exec(a),
        cli::Command::Sweep(a) => cmd::sweep::exec(a),
        cli::Command::Study(a) => cmd::study::exec(a),
        cli::Command::Bench(a) => cmd::bench::exec(a),
    });
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
