//! `raykit rule NAME|CODE` explains one rule; `raykit rule --all` lists
//! them. The text is the registry's, the same the SARIF output carries.

use std::process::ExitCode;

use clap::Args;
use raykit_lint::{rules, Rule, RULES};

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
            print!("{}", explain(rule));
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

fn explain(rule: &Rule) -> String {
    let indent =
        |text: &str| -> String { text.lines().map(|line| format!("    {line}\n")).collect() };
    format!(
        "{} {}: {}\ncategory: {}, default severity: {}{}\n\n{}\n\nBad:\n{}\nGood:\n{}",
        rule.code,
        rule.name,
        rule.summary,
        rule.category.as_str(),
        rule.severity.as_str(),
        match rule.found {
            rules::Found::Lint => "",
            rules::Found::Build => ", found while the scene is built",
            rules::Found::Preprocessor => ", found by the preprocessor",
        },
        rule.explanation,
        indent(rule.bad),
        indent(rule.good),
    )
}
