//! What the examples that read a scenario file share.

use omaco_model::Scenario;

/// The scenario file named by `path`; its error, or the usage when none is named, ends
/// the example with exit code 2.
pub fn scenario(path: Option<String>, usage: &str) -> Scenario {
    let Some(path) = path else {
        eprintln!("usage: {usage}");
        std::process::exit(2);
    };
    Scenario::from_path(std::path::Path::new(&path)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    })
}
