//! `gpsins-hil`: see `gpsins-hil --help` and the crate documentation.

use clap::Parser;
use gpsins_hil::cli::{Cli, Command};
use gpsins_hil::commands::{run_replay, run_udp};
use gpsins_hil::packet::layouts_json;
use gpsins_hil::Error;
use std::process::ExitCode;

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Replay(a) => run_replay(&a),
        Command::Udp(a) => run_udp(&a),
        Command::Layout => Ok(layouts_json()),
    };
    match result {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("gpsins-hil: error: {e}");
            ExitCode::from(if matches!(e, Error::Usage(_)) { 2 } else { 1 })
        }
    }
}
