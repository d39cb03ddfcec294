//! `raykit rule NAME|CODE` explains one rule; `raykit rule --all` lists
//! them. The text is the registry's, the same the SARIF output carries.

use std::process::ExitCode;

use clap::Args;
use raykit_lint::{rules, RULES};

#[derive(Args)]
pub struct RuleArgs {
    /// A rule's name (`unused-surface`) or code (`RK204`).
    #[arg(required_unless_present = "all", conflicts_with = "all")]
    pub rule: Option<String>,
    /// List every rule: code, name, default severity and summary.
    #[arg(long)]
    pub all: bool,
}

pub fn run(args: &RuleArgs) -> ExitCode {
    if args.all {
        print!("{}", list());
        return ExitCode::SUCCESS;
    }
    let name = args.rule.as_deref().unwrap_or_default();
    match rules::find(name) {
        Some(rule) => {
            print!("{}", rule.explain());
            ExitCode::SUCCESS
        }
        None => {
            eprintln!("error: no rule named `{name}`; `raykit rule --all` lists them");
            ExitCode::from(2)
        }
    }
}

fn list() -> String {
    let width = RULES.iter().map(|rule| rule.name.len()).max().unwrap_or(0);
    RULES
        .iter()
        .map(|rule| {
            format!(
                "{}  {:width$}  {:7}  {}\n",
                rule.code,
                rule.name,
                rule.severity.as_str(),
                rule.summary
            )
        })
        .collect()
}
