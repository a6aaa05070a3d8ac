//! The command line, as clap derives it. Values are checked here as far as a flag alone
//! allows (numbers in range, known choices); everything that needs a file is checked by
//! the commands.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

const MAIN_HELP: &str = "\
Examples:
  omaco solve                                   # the built-in paper-complete-10, OMACO
  omaco solve configs/scenarios/paper-incomplete-15.toml --planner aco --seed 3
  omaco verify paper-complete-10.plan.json
  omaco evaluate paper-complete-10.plan.json --json
  omaco compare --planners omaco,aco --seeds 10
  omaco plot paper-complete-10.plan.json --out figures
  omaco export paper-complete-10.plan.json --format geojson --out plan.geojson
  omaco import-graph grid.graph --scale 100 --out grid.toml

Exit codes: 0 success, 1 `verify` found a problem, 2 bad input.
Guide: docs/cli.md";

const SOLVE_HELP: &str = "\
Planner, seed, ants and iterations default to the scenario's [solver] table, then to
omaco, seed 1 and the paper's Table 1 (15 ants, 200 iterations). The same seed gives the
same plan whatever --threads is.

SCENARIO may also name a built-in scenario (paper-complete-10, paper-incomplete-15).
The plan is written to <scenario name>.plan.json in the current folder unless --out is
given; the write is atomic (a temporary file, then a rename).

Examples:
  omaco solve
  omaco solve configs/scenarios/paper-incomplete-15.toml --planner aco --seed 3
  omaco solve my-site.toml --ants 10 --iterations 50 --threads 2 --out runs/site.plan.json
  omaco solve paper-complete-10 --planner random --rollouts 3000 --quiet";

const VERIFY_HELP: &str = "\
Rebuilds the instance from the plan file alone, runs the model's checker (constraints
(2)-(6) of model.md, and edge swaps), recomputes the costs and compares them with the
file's claims.

Exit codes: 0 clean; 1 a constraint is broken or a claim does not hold; 2 unreadable
input.

Example:
  omaco verify paper-complete-10.plan.json";

const EVALUATE_HELP: &str = "\
Per task node: visits (steps at which it is occupied, k = 1 included), number of
periods, max and mean period, entropy H_i, overdue max(0, max period - T_i) and T_i;
then J1, J2, J, the minimum entropy and the worst node.

Examples:
  omaco evaluate paper-complete-10.plan.json
  omaco evaluate paper-complete-10.plan.json --reading with-tail --json";

const COMPARE_HELP: &str = "\
Runs each planner on seeds 1..=N (runs in parallel across seeds; every run is
deterministic) and prints one row per planner: J1, J2 and J as mean ± sample sd (runs with
an infinite J2 or J are counted apart), the worst normalised period max_i(max period /
T_i) as mean and max over the runs, the share of runs with J1 = 0, the runs that break a
constraint, and the wall time per run (measured while runs share the machine; use
--threads 1 for undisturbed timings).

--ants and --iterations set the colony planners (omaco, aco); --rollouts sets the others
(default 1 construction).

Examples:
  omaco compare --planners omaco,aco --seeds 10
  omaco compare configs/scenarios/paper-incomplete-15.toml --planners omaco,aco,random \\
      --seeds 5 --ants 8 --iterations 50 --rollouts 400 --format csv > compare.csv";

const PLOT_HELP: &str = "\
Writes DIR/graph.svg, DIR/graph.png (the discretised graph), DIR/paths.svg,
DIR/paths.png (the UAV paths) and DIR/periods.svg, DIR/periods.png (each task node's
periods against T_i). DIR is created if it does not exist (its parent must).

Example:
  omaco plot paper-complete-10.plan.json --out figures";

const EXPORT_HELP: &str = "\
Waypoints are each UAV's task nodes and turning points (virtual nodes on a straight
stretch are dropped; the first and last positions are kept). Local x/y metres become
latitude/longitude around --origin with an equirectangular approximation (R = 6378137 m);
for sites within 5 km of the origin the error is below 0.7 % of the distance (35 m at
5 km), see docs/cli.md.

Formats:
  geojson   one file: a FeatureCollection, one LineString per UAV ([lon, lat])
  qgc-wpl   a folder: uav-<id>.waypoints per UAV, QGroundControl WPL 110 (home, then
            NAV_WAYPOINTs at --altitude metres relative to home)
  csv       one file: uav,step,time_s,node,x,y for every step (local metres, no origin)

Examples:
  omaco export paper-complete-10.plan.json --format geojson --out plan.geojson
  omaco export paper-complete-10.plan.json --format qgc-wpl --origin 52.52,13.405 --altitude 40 --out missions
  omaco export paper-complete-10.plan.json --format csv --out steps.csv";

const IMPORT_HELP: &str = "\
Reads a patrolling_sim .graph map and writes a scenario TOML with δ = 40 m and v = 8 m/s.
What is left out is derived from the graph:
  --scale   the smallest whole factor at which the mean edge is at least two segments;
  --period  auto: every node the same period T = max(1.5 L / M, C - 1) steps, L a closed
            walk through all nodes, C the steps a plan cut from that walk needs to visit
            every node from the starts;
  --steps   max(500, 4 T + 1, C).
All UAVs start at node \"0\" when its degree lets them leave on distinct edges, otherwise
at distinct nodes of highest degree. The flags used and how the values were derived are
recorded in comments at the top of the file. A horizon in which the fleet cannot visit
every node is refused; one that may be too short, or a period no fleet of M can meet, is
warned about.

Examples:
  omaco import-graph grid.graph --out grid.toml
  omaco import-graph cumberland.graph --scale 50 --period 600 --uavs 4 --steps 800 --out cumberland.toml";

#[derive(Debug, Parser)]
#[command(
    name = "omaco",
    version,
    about = "Multi-UAV persistent-monitoring path planning (OMACO and baselines)",
    after_help = MAIN_HELP,
    propagate_version = true,
    disable_help_subcommand = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan a scenario and write the plan file
    #[command(after_help = SOLVE_HELP)]
    Solve(SolveArgs),
    /// Check a plan file: constraints, swaps, recomputed costs, claims
    #[command(after_help = VERIFY_HELP)]
    Verify(VerifyArgs),
    /// Per-node periods, entropies and overdue of a plan file, and its costs
    #[command(after_help = EVALUATE_HELP)]
    Evaluate(EvaluateArgs),
    /// Run several planners over several seeds and tabulate the results
    #[command(after_help = COMPARE_HELP)]
    Compare(CompareArgs),
    /// Draw the graph, the paths and the periods of a plan file (SVG and PNG)
    #[command(after_help = PLOT_HELP)]
    Plot(PlotArgs),
    /// Export a plan's waypoints as GeoJSON, QGroundControl WPL or CSV
    #[command(after_help = EXPORT_HELP)]
    Export(ExportArgs),
    /// Make a scenario file of a patrolling_sim .graph map
    #[command(after_help = IMPORT_HELP)]
    ImportGraph(ImportArgs),
}

/// A whole number >= 1.
fn positive(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("{s:?} is not a whole number")),
    }
}

/// A finite number > 0.
fn positive_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(_) => Err("must be finite and > 0".into()),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// A finite number >= 0.
fn non_negative_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(_) => Err("must be finite and >= 0".into()),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

fn origin(s: &str) -> Result<omaco_cli::geo::Origin, String> {
    omaco_cli::geo::Origin::parse(s).map_err(|e| e.to_string())
}

/// How import-graph sets the periods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PeriodArg {
    Auto,
    Seconds(f64),
}

fn period(s: &str) -> Result<PeriodArg, String> {
    if s == "auto" {
        return Ok(PeriodArg::Auto);
    }
    positive_f64(s)
        .map(PeriodArg::Seconds)
        .map_err(|e| format!("{e} (or `auto`)"))
}

/// Planner names, in the order given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlannerList(pub Vec<String>);

fn planner_list(s: &str) -> Result<PlannerList, String> {
    let v: Vec<String> = s
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(str::to_string)
        .collect();
    if v.is_empty() {
        return Err("give at least one planner name".into());
    }
    Ok(PlannerList(v))
}

#[derive(Debug, Args)]
pub struct SolveArgs {
    /// Scenario file, or a built-in name [default: the built-in paper-complete-10]
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,
    /// Planner (omaco, aco, random, conscientious, ...) [default: scenario's solver.name, then omaco]
    #[arg(short, long, value_name = "NAME")]
    pub planner: Option<String>,
    /// Random seed [default: scenario's solver.seed, then 1]
    #[arg(short, long, value_name = "S")]
    pub seed: Option<u64>,
    /// Ants per iteration of a colony planner [default: scenario's solver.ants, then 15]
    #[arg(long, value_name = "Z", value_parser = positive, allow_hyphen_values = true)]
    pub ants: Option<usize>,
    /// Iterations of a colony planner [default: scenario's solver.iterations, then 200]
    #[arg(long, value_name = "N", value_parser = positive, allow_hyphen_values = true)]
    pub iterations: Option<usize>,
    /// Constructions of a non-colony planner (random, markov, ...) [default: 1]
    #[arg(long, value_name = "R", value_parser = positive, allow_hyphen_values = true)]
    pub rollouts: Option<usize>,
    /// Worker threads [default: one per core]; the plan does not depend on it
    #[arg(short = 'j', long, value_name = "T", value_parser = positive, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Plan file to write [default: <scenario name>.plan.json in the current folder]
    #[arg(short, long, value_name = "PLAN.json")]
    pub out: Option<PathBuf>,
    /// No progress bar
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReadingArg {
    /// Only completed periods count (the paper's (12))
    Paper,
    /// The open interval after a node's last visit counts too
    WithTail,
}

#[derive(Debug, Args)]
pub struct EvaluateArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// Reading of J1 [default: the plan file's]
    #[arg(long, value_enum)]
    pub reading: Option<ReadingArg>,
    /// Print one JSON object instead of tables
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Markdown,
    Csv,
}

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scenario file, or a built-in name [default: the built-in paper-complete-10]
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,
    /// Comma-separated planner names
    #[arg(short, long, value_name = "A,B,...", value_parser = planner_list, default_value = "omaco,aco")]
    pub planners: PlannerList,
    /// Seeds 1..=N for every planner
    #[arg(short = 'n', long, value_name = "N", value_parser = positive, default_value_t = 10, allow_hyphen_values = true)]
    pub seeds: usize,
    /// Table format
    #[arg(long, value_enum, default_value_t = TableFormat::Markdown)]
    pub format: TableFormat,
    /// Ants per iteration of the colony planners [default: scenario's, then 15]
    #[arg(long, value_name = "Z", value_parser = positive, allow_hyphen_values = true)]
    pub ants: Option<usize>,
    /// Iterations of the colony planners [default: scenario's, then 200]
    #[arg(long, value_name = "N", value_parser = positive, allow_hyphen_values = true)]
    pub iterations: Option<usize>,
    /// Constructions of the other planners [default: 1]
    #[arg(long, value_name = "R", value_parser = positive, allow_hyphen_values = true)]
    pub rollouts: Option<usize>,
    /// Worker threads [default: one per core]; results do not depend on it
    #[arg(short = 'j', long, value_name = "T", value_parser = positive, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// No progress bar
    #[arg(short, long)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// Folder for the figures
    #[arg(short, long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// GeoJSON FeatureCollection, one LineString per UAV
    Geojson,
    /// QGroundControl WPL 110, one file per UAV in a folder
    QgcWpl,
    /// Every step of every UAV, local metres
    Csv,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// Output format
    #[arg(short, long, value_enum)]
    pub format: ExportFormat,
    /// Latitude,longitude of local (0, 0) in degrees [default: 47.397742,8.545594, the
    /// PX4/ArduPilot simulators' default home]
    #[arg(long, value_name = "LAT,LON", value_parser = origin, allow_hyphen_values = true)]
    pub origin: Option<omaco_cli::geo::Origin>,
    /// Flight altitude relative to home, metres (qgc-wpl)
    #[arg(long, value_name = "M", value_parser = non_negative_f64, default_value_t = 30.0, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Output file (geojson, csv) or folder (qgc-wpl)
    #[arg(short, long, value_name = "PATH")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// patrolling_sim map
    #[arg(value_name = "FILE.graph")]
    pub map: PathBuf,
    /// Factor on every length of the map [default: the smallest whole factor giving a mean edge of two segments]
    #[arg(long, value_name = "S", value_parser = positive_f64, allow_hyphen_values = true)]
    pub scale: Option<f64>,
    /// Period of every node: `auto` or seconds
    #[arg(long, value_name = "auto|SECONDS", value_parser = period, default_value = "auto", allow_hyphen_values = true)]
    pub period: PeriodArg,
    /// Number of UAVs M
    #[arg(long, value_name = "M", value_parser = positive, default_value_t = 3, allow_hyphen_values = true)]
    pub uavs: usize,
    /// Horizon K, steps [default: max(500, four periods, the steps to visit every node)]
    #[arg(long, value_name = "K", value_parser = positive, allow_hyphen_values = true)]
    pub steps: Option<usize>,
    /// Scenario file to write
    #[arg(short, long, value_name = "SCENARIO.toml")]
    pub out: PathBuf,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }
}
