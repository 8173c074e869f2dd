//! `mico convert IN.mps OUT.mps|OUT.lp`

use super::CliResult;
use mico::dsl::io::{read_mps_file, write_lp, write_mps};
use mico::dsl::{lower, LowerOptions};
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `mico convert`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input MPS file (free or fixed format).
    input: PathBuf,
    /// Output file: `.mps` or `.lp`.
    output: PathBuf,
}

pub fn run(a: Args) -> CliResult {
    let ext = a.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let ext = match ext.as_deref() {
        Some(e @ ("mps" | "lp")) => e.to_string(),
        other => {
            return Err(format!(
                "output `{}`: extension {:?} is not supported (expected `.mps` or `.lp`)",
                a.output.display(),
                other.unwrap_or("")
            )
            .into())
        }
    };
    super::solver_args::check_output_path("output", &a.output)?;
    let model = read_mps_file(&a.input)?;
    // No passes: the file is written as the model is.
    let form = lower(&model, &LowerOptions::plain())?.form;
    let out =
        BufWriter::new(File::create(&a.output).map_err(|e| format!("cannot create `{}`: {e}", a.output.display()))?);
    if ext == "mps" {
        write_mps(&form, out)?;
    } else {
        let names = write_lp(&form, out)?;
        if !names.renamed.is_empty() {
            eprintln!("renamed {} names that LP format forbids", names.renamed.len());
        }
    }
    println!("wrote {} ({} columns, {} rows)", a.output.display(), form.num_cols(), form.num_rows());
    Ok(ExitCode::SUCCESS)
}
