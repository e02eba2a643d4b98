//! `softplan solvers`: the optimizer registry.

use clap::Args;

use crate::output;

/// Arguments of `softplan solvers`.
#[derive(Debug, Args)]
pub struct SolversArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Run `softplan solvers`.
pub fn run(args: SolversArgs) -> anyhow::Result<()> {
    let all = softplan_optim::backends();
    if args.json {
        return output::json(&all);
    }
    output::line(format!(
        "{:<22} {:<11} {:<12} {:<6} {:<8} summary",
        "name", "derivatives", "constraints", "bounds", "built"
    ))?;
    for b in &all {
        let cons = match (b.inequality, b.equality) {
            (true, true) => "ineq+eq",
            (true, false) => "ineq",
            (false, true) => "eq",
            (false, false) => "none",
        };
        let built = if b.built {
            "yes".to_string()
        } else {
            format!(
                "no ({})",
                b.feature.map_or("?".into(), |f| format!("--features {f}"))
            )
        };
        output::line(format!(
            "{:<22} {:<11} {:<12} {:<6} {:<8} {}",
            b.name,
            if b.uses_derivatives { "yes" } else { "no" },
            cons,
            if b.bounds { "yes" } else { "no" },
            built,
            b.summary
        ))?;
    }
    Ok(())
}
