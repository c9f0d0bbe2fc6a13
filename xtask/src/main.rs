//! `cargo xtask codegen [--check]`.

use std::process::ExitCode;

use xtask::codegen::{self, Stale};

const USAGE: &str = "usage: cargo xtask codegen [--check]
  codegen          regenerate shaders/generated/*.wgsl, the Rust evaluators and the shader registry
  codegen --check  exit non-zero, naming each stale file, if anything on disk would change";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let check = match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["codegen"] => false,
        ["codegen", "--check"] => true,
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    let root = codegen::workspace_root();
    let outputs = match codegen::generate(&root) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    if check {
        let stale = codegen::stale_files(&root, &outputs);
        for s in &stale {
            match s {
                Stale::Differs(p) => {
                    eprintln!("stale: {} (run `cargo xtask codegen`)", p.display())
                }
                Stale::Extra(p) => eprintln!("stale: {} is not generated any more", p.display()),
            }
        }
        if stale.is_empty() {
            println!("codegen: {} generated files up to date", outputs.len());
            ExitCode::SUCCESS
        } else {
            eprintln!("codegen --check: {} stale file(s)", stale.len());
            ExitCode::FAILURE
        }
    } else {
        match codegen::write(&root, &outputs) {
            Ok(changed) => {
                println!(
                    "codegen: {} generated files, {} changed",
                    outputs.len(),
                    changed.len()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        }
    }
}
