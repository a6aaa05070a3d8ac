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
  omaco size paper-complete-10                  # how many UAVs, beside the lower bound

Exit codes: 0 success, 1 `verify` found a problem, 2 bad input, 3 the plan written breaks a
constraint (`solve`, `replan`, `continue`), 130 / 143 interrupted.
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
DIR/paths.png (the UAV paths), DIR/periods.svg, DIR/periods.png (each task node's
periods against T_i) and DIR/timeline.svg, DIR/timeline.png (steps against UAVs, every
task-node visit marked, late ones in red). Labels are drawn only where they fit. DIR is
created if it does not exist (its parent must).

Example:
  omaco plot paper-complete-10.plan.json --out figures";

const EXPORT_HELP: &str = "\
Waypoints are each UAV's task nodes and turning points (virtual nodes on a straight
stretch are dropped; the first and last positions are kept). Local x/y metres become
latitude/longitude around --origin with an equirectangular approximation (R = 6378137 m);
for sites within 5 km of the origin the error is below 0.7 % of the distance (35 m at
5 km), see docs/cli.md.

Formats:
  geojson   one file: a FeatureCollection, one route per UAV ([lon, lat], with the step
            and time of every vertex) and one Point per task node
  qgc-wpl   a folder: uav-<id>.waypoints per UAV, QGroundControl WPL 110
  qgc-plan  a folder: uav-<id>.plan per UAV, QGroundControl's JSON plan
  csv       one file: uav,step,time_s,index,kind,label,x_m,y_m[,lat_deg,lon_deg] for
            every step (lat/lon when --origin is given)

Missions (qgc-wpl, qgc-plan): home (spread around the first waypoint by --home-offset),
NAV_TAKEOFF to the UAV's layer (--altitude + (m - 1) x --altitude-step), then the route
with DO_CHANGE_SPEED items so that every waypoint is reached at the plan's step (within
0.1 s; time 0 = reaching the first waypoint), then --end (rtl, land or loop). A report per
UAV gives legs, speeds, turns sharper than --turn-threshold and the arrival error left.
The mission flags are refused with the other formats.

Examples:
  omaco export paper-complete-10.plan.json --format geojson --out plan.geojson
  omaco export paper-complete-10.plan.json --format qgc-wpl --origin 52.52,13.405 --altitude 40 --out missions
  omaco export paper-complete-10.plan.json --format qgc-plan --altitude 30 --altitude-step 5 --end land --out plans
  omaco export paper-complete-10.plan.json --format csv --origin 52.52,13.405 --out steps.csv";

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

const VIEW_HELP: &str = "\
Writes one HTML file with everything inline (no network, no CDN): the graph, each UAV
moving step by step, a time slider with play/pause, task nodes coloured by their waiting
time against their period, and a node's visits, periods and entropy on hover. The page
opens at the step of a URL fragment `#step=K` (e.g. plan.html#step=120).

Example:
  omaco view paper-complete-10.plan.json --out plan.html";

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
    /// Write a self-contained HTML page that plays a plan in the browser
    #[command(after_help = VIEW_HELP)]
    View(ViewArgs),
    /// How many UAVs a site needs (or how short its periods can be), with the lower bound
    #[command(after_help = SIZE_HELP)]
    Size(SizeArgs),
    /// Replan a plan file after an event (a lost UAV, a new UAV, a new period) at a step
    #[command(after_help = REPLAN_HELP)]
    Replan(ReplanArgs),
    /// Extend a plan file by more steps from its final state
    #[command(after_help = CONTINUE_HELP)]
    Continue(ContinueArgs),
}

const REPLAN_HELP: &str = "\
The event happens at step STEP: steps 1..=STEP are kept exactly as flown (a lost UAV's
last position is at STEP, a new UAV stands on its node at STEP), and every UAV that is
mid-edge at STEP finishes that edge. The rest of the horizon is planned from the state at
STEP (each node's waiting carried over) by any planner. The result is one plan file over
the whole horizon, checked across the seam, with the parent file's hash recorded.
Guide: docs/operations.md

Exit codes: 0 written and clean; 2 bad input or a bad event; 3 the returned plan breaks a
constraint (written all the same).

A new site (--site, or --add-node / --remove-node for a file that only adds or only
removes task nodes) is a scenario file; only its [world], [[nodes]] and [graph] are
compared with the plan's by node id. A new node counts from STEP on (never visited), a
removed one until STEP and needs no visit; kept nodes keep their positions, kept edges
their lengths, and an edge the kept steps fly cannot be dropped.

Examples:
  omaco replan plan.json --at 250 --lose 2 --out replanned.json
  omaco replan plan.json --at 100 --add-uav 7 --period 3=150 --planner omaco --seed 4
  omaco replan plan.json --at 250 --add-node site-with-11.toml";

const CONTINUE_HELP: &str = "\
Plans K2 more steps from the plan's final state (waiting carried over, UAVs mid-edge
finish their edge) and writes one plan over all K + K2 steps, the first K the parent's.
A loop plan ([horizon] mode = \"loop\") is continued by flying its lap again: K2 must be
a multiple of K, nothing is planned, and the result is a loop plan of the laps.

Example:
  omaco continue plan.json --steps 500 --out next.json";

#[derive(Debug, Args)]
pub struct ReplanArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// The step of the event: steps 1..=STEP are kept
    #[arg(long, value_name = "STEP", value_parser = positive, allow_hyphen_values = true)]
    pub at: usize,
    /// Lose UAV m (1-based id) after STEP (repeatable)
    #[arg(long, value_name = "UAV", value_parser = positive, allow_hyphen_values = true)]
    pub lose: Vec<usize>,
    /// A new UAV on task node NODE (its label) at STEP (repeatable)
    #[arg(long = "add-uav", value_name = "NODE")]
    pub add_uav: Vec<String>,
    /// Task node NODE's expected period becomes SECONDS (repeatable)
    #[arg(long, value_name = "NODE=SECONDS")]
    pub period: Vec<String>,
    /// The site changes at STEP to the one of this scenario file: nodes and edges added
    /// or removed (compared with the plan's by node id)
    #[arg(long, value_name = "SCENARIO.toml", conflicts_with_all = ["add_node", "remove_node"])]
    pub site: Option<PathBuf>,
    /// As --site, for a file that adds task nodes and removes none
    #[arg(
        long = "add-node",
        value_name = "SCENARIO.toml",
        conflicts_with = "remove_node"
    )]
    pub add_node: Option<PathBuf>,
    /// As --site, for a file that removes task nodes and adds none
    #[arg(long = "remove-node", value_name = "SCENARIO.toml")]
    pub remove_node: Option<PathBuf>,
    #[command(flatten)]
    pub run: OpsRun,
}

#[derive(Debug, Args)]
pub struct ContinueArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// Steps to add, K2
    #[arg(long, value_name = "K2", value_parser = positive, allow_hyphen_values = true)]
    pub steps: usize,
    #[command(flatten)]
    pub run: OpsRun,
}

/// How `replan` and `continue` plan the rest.
#[derive(Debug, Args)]
pub struct OpsRun {
    /// Planner [default: omaco-ls]
    #[arg(short, long, value_name = "NAME")]
    pub planner: Option<String>,
    /// Random seed [default: 1]
    #[arg(short, long, value_name = "S")]
    pub seed: Option<u64>,
    /// Ants per iteration of a colony planner
    #[arg(long, value_name = "Z", value_parser = positive, allow_hyphen_values = true)]
    pub ants: Option<usize>,
    /// Iterations of a colony planner
    #[arg(long, value_name = "N", value_parser = positive, allow_hyphen_values = true)]
    pub iterations: Option<usize>,
    /// Constructions of a non-colony planner
    #[arg(long, value_name = "R", value_parser = positive, allow_hyphen_values = true)]
    pub rollouts: Option<usize>,
    /// Plan file to write [default: <plan>.replanned.json or <plan>.continued.json]
    #[arg(short, long, value_name = "PLAN.json")]
    pub out: Option<PathBuf>,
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

/// A change of heading in [0, 180] degrees: no turn is sharper than turning back.
fn degrees(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if (0.0..=180.0).contains(&x) => Ok(x),
        Ok(_) => Err("must lie in [0, 180] degrees (180: turning back)".into()),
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
    /// Planner (omaco-ls, omaco, aco, random, conscientious, ...) [default: scenario's solver.name, then omaco-ls]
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
    /// Constructions of a non-colony planner (random, markov, ...; omaco-ls: its whole effort) [default: 1; omaco-ls: ants x iterations]
    #[arg(long, value_name = "R", value_parser = positive, allow_hyphen_values = true)]
    pub rollouts: Option<usize>,
    /// Pheromone layout of a colony planner [default: scenario's solver.pheromone, then shared]
    #[arg(long, value_enum, value_name = "LAYOUT")]
    pub pheromone: Option<PheromoneArg>,
    /// Worker threads [default: one per core]; the plan does not depend on it
    #[arg(short = 'j', long, value_name = "T", value_parser = positive, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Plan file to write [default: <scenario name>.plan.json in the current folder]
    #[arg(short, long, value_name = "PLAN.json")]
    pub out: Option<PathBuf>,
    /// No progress bar
    #[arg(short, long)]
    pub quiet: bool,
    /// Run even when the estimate says it would take over 10 minutes or 4 GiB of memory
    #[arg(long)]
    pub allow_long: bool,
    /// Print where the time went (start-up, scenario, discretisation, search, metrics,
    /// plan file, ...) on stderr after the summary
    #[arg(long)]
    pub timings: bool,
}

#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// Check even when the metrics are estimated to take over 10 minutes or 4 GiB
    #[arg(long)]
    pub allow_long: bool,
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
    /// Evaluate even when the metrics are estimated to take over 10 minutes or 4 GiB
    #[arg(long)]
    pub allow_long: bool,
}

/// The two pheromone readings of `model.md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PheromoneArg {
    /// One pheromone on the edges of G for the whole fleet (the paper's (19)-(21))
    Shared,
    /// One pheromone layer per UAV
    PerUav,
}

impl From<PheromoneArg> for omaco_model::Pheromone {
    fn from(p: PheromoneArg) -> Self {
        match p {
            PheromoneArg::Shared => omaco_model::Pheromone::Shared,
            PheromoneArg::PerUav => omaco_model::Pheromone::PerUav,
        }
    }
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
    /// Pheromone layout of the colony planners [default: scenario's, then shared]
    #[arg(long, value_enum, value_name = "LAYOUT")]
    pub pheromone: Option<PheromoneArg>,
    /// Worker threads [default: one per core]; results do not depend on it
    #[arg(short = 'j', long, value_name = "T", value_parser = positive, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// No progress bar
    #[arg(short, long)]
    pub quiet: bool,
    /// Run even when the estimate says it would take over 10 minutes or 4 GiB of memory
    #[arg(long)]
    pub allow_long: bool,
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
    /// QGroundControl .plan (JSON), one file per UAV in a folder
    QgcPlan,
}

/// What a mission does after its last waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EndArg {
    /// Return to launch
    Rtl,
    /// Land at the last waypoint
    Land,
    /// Fly the route again (DO_JUMP back to the first waypoint, for ever)
    Loop,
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
    /// Altitude of the first UAV relative to home, metres [default: 30] (missions)
    #[arg(long, value_name = "M", value_parser = non_negative_f64, allow_hyphen_values = true)]
    pub altitude: Option<f64>,
    /// Each further UAV flies this many metres higher [default: 5] (missions)
    #[arg(long, value_name = "M", value_parser = non_negative_f64, allow_hyphen_values = true)]
    pub altitude_step: Option<f64>,
    /// Homes spread on a circle of this radius around the first waypoint, metres
    /// [default: 10] (missions)
    #[arg(long, value_name = "M", value_parser = non_negative_f64, allow_hyphen_values = true)]
    pub home_offset: Option<f64>,
    /// Slowest leg speed allowed, m/s [default: 0.5] (missions)
    #[arg(long, value_name = "V", value_parser = positive_f64, allow_hyphen_values = true)]
    pub min_speed: Option<f64>,
    /// Fastest leg speed allowed, m/s [default: 20] (missions)
    #[arg(long, value_name = "V", value_parser = positive_f64, allow_hyphen_values = true)]
    pub max_speed: Option<f64>,
    /// After the last waypoint [default: rtl] (missions)
    #[arg(long, value_enum)]
    pub end: Option<EndArg>,
    /// Turns sharper than this (change of heading, degrees) are reported [default: 90]
    /// (missions)
    #[arg(long, value_name = "DEG", value_parser = degrees, allow_hyphen_values = true)]
    pub turn_threshold: Option<f64>,
    /// Output file (geojson, csv) or folder (qgc-wpl, qgc-plan)
    #[arg(short, long, value_name = "PATH")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Plan file (omaco-plan/1)
    #[arg(value_name = "PLAN.json")]
    pub plan: PathBuf,
    /// HTML file to write
    #[arg(short, long, value_name = "PAGE.html")]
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

const SIZE_HELP: &str = "\
From the model's lower bound upwards (docs/sizing.md), plans the site with M UAVs on seeds
1..=N and stops at the smallest M whose runs meet every period (J1 = 0 and no broken
constraint) in at least --share of the seeds; the row for M + 1 is shown beside it. Extra
UAVs start on the task nodes farthest from the other starts (a common base keeps them
while its edges allow). With --scale-periods the fleet stays as the scenario has it and
the search is over a common factor on all periods instead (bisection from the bound).

J1 is read with the tail counted by default (a node must not be left after its last
visit), since that is what \"every site is revisited in time\" means; --reading paper
uses the paper's reading, under which the bound is weak.

Writes the best plan of the answer (--out) and a figure, STEM.svg and STEM.png
(--figure): the share of seeds meeting the periods and J against M (or the factor).
Progress goes to stderr, the table to stdout.

Examples:
  omaco size configs/scenarios/paper-complete-10.toml
  omaco size paper-incomplete-15 --planner greedy-overdue --rollouts 200 --seeds 10
  omaco size my-site.toml --scale-periods --share 1 --out tight.plan.json";

/// The most UAVs `omaco size` tries: every fleet is planned over all seeds.
pub const MAX_SIZE_UAVS: usize = 64;

/// A share in (0, 1].
fn share(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 && x <= 1.0 => Ok(x),
        Ok(_) => Err("must be in (0, 1]".into()),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

/// A fleet size in 1..=MAX_SIZE_UAVS.
fn size_uavs(s: &str) -> Result<usize, String> {
    let n = positive(s)?;
    if n > MAX_SIZE_UAVS {
        return Err(format!(
            "{n} UAVs: at most {MAX_SIZE_UAVS} (each fleet size is planned over all seeds)"
        ));
    }
    Ok(n)
}

/// The most seeds of `omaco size`.
pub const MAX_SIZE_SEEDS: usize = 1000;

fn size_seeds(s: &str) -> Result<usize, String> {
    let n = positive(s)?;
    if n > MAX_SIZE_SEEDS {
        return Err(format!("{n} seeds: at most {MAX_SIZE_SEEDS}"));
    }
    Ok(n)
}

#[derive(Debug, Args)]
pub struct SizeArgs {
    /// Scenario file, or a built-in name [default: the built-in paper-complete-10]
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,
    /// Planner [default: omaco-ls]
    #[arg(short, long, value_name = "NAME")]
    pub planner: Option<String>,
    /// Seeds 1..=N for every fleet size
    #[arg(short = 'n', long, value_name = "N", value_parser = size_seeds, default_value_t = 5, allow_hyphen_values = true)]
    pub seeds: usize,
    /// Share of seeds that must meet the periods
    #[arg(long, value_name = "S", value_parser = share, default_value_t = 0.8, allow_hyphen_values = true)]
    pub share: f64,
    /// Largest fleet to try
    #[arg(long, value_name = "M", value_parser = size_uavs, default_value_t = 16, allow_hyphen_values = true)]
    pub max_uavs: usize,
    /// Keep the scenario's fleet; search the tightest common factor on the periods
    #[arg(long)]
    pub scale_periods: bool,
    /// Reading of J1 for "meets the periods"
    #[arg(long, value_enum, default_value_t = ReadingArg::WithTail)]
    pub reading: ReadingArg,
    /// Ants per iteration of a colony planner [default: scenario's solver.ants, then 15]
    #[arg(long, value_name = "Z", value_parser = positive, allow_hyphen_values = true)]
    pub ants: Option<usize>,
    /// Iterations of a colony planner [default: scenario's solver.iterations, then 200]
    #[arg(long, value_name = "N", value_parser = positive, allow_hyphen_values = true)]
    pub iterations: Option<usize>,
    /// Constructions of a non-colony planner [default: 1]
    #[arg(long, value_name = "R", value_parser = positive, allow_hyphen_values = true)]
    pub rollouts: Option<usize>,
    /// Worker threads [default: one per core]; results do not depend on it
    #[arg(short = 'j', long, value_name = "T", value_parser = positive, allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Plan file of the answer [default: <scenario name>.size.plan.json]
    #[arg(short, long, value_name = "PLAN.json")]
    pub out: Option<PathBuf>,
    /// Figure path without extension [default: <scenario name>.size]
    #[arg(long, value_name = "STEM")]
    pub figure: Option<PathBuf>,
    /// No progress on stderr
    #[arg(short, long)]
    pub quiet: bool,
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
