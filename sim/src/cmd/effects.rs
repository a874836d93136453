//! `grains effects --list`: the registry, one line per law.

use crate::cli::EffectsArgs;
use grains_core::effects::registry::EFFECTS;
use std::process::ExitCode;

/// Prints every law with its slot, keys and note section.
pub fn exec(_args: EffectsArgs) -> anyhow::Result<ExitCode> {
    println!(
        "{:<10} {:<18} {:<16} summary / keys",
        "section", "model", "note"
    );
    for e in EFFECTS {
        println!(
            "{:<10} {:<18} {:<16} {}",
            e.slot.section(),
            e.name,
            e.note,
            e.summary
        );
        println!("{:<10} {:<18} {:<16}   keys: {}", "", "", "", e.keys);
    }
    Ok(ExitCode::SUCCESS)
}
