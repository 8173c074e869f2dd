//! `mico bench [--backends highs,bnb,race] [--scenes DIR] [--repeat N] [--time-limit S] [--csv OUT.csv]
//! [--formulations body,paper] [--symmetry on,off,lex] [--disjunctions bigm,hull] [--print-bounds]
//! [--reduced-costs on|off] [--strong-branching-candidates N] [--strong-branching-iterations N]
//! [--adaptive-strong-branching on|off] [--dive-after-level-dive on|off] [--probing on|off]`:
//! the main job. Solves every scene with every compiled backend (`bnb`, with its default
//! threads, is `mico solve`'s default), and with the race of them when there are two, for every
//! listed formulation, symmetry choice and disjunction lowering; then prints one table; with `--print-bounds`, each
//! scene and formulation's derived big-Ms and McCormick ranges first.
//!
//! Each combination runs `--repeat` times when its first run decided (a run stopped by the time
//! limit is not repeated: its time is the limit); the table shows the median time.

use super::solve::{bounds_report, parse_symmetry, ModelArgs, Symmetry};
use super::solver_args::{check_output_path, default_threads, time_limit, validate_flags, BnbArgs};
use super::CliResult;
use indicatif::{ProgressBar, ProgressStyle};
use mico::backends::BackendKind;
use mico::contact::exact::{plan_exact, ExactOptions};
use mico::contact::formulation::TorqueForm;
use mico::contact::planner::{plan, prepare, Plan, PlanOptions};
use mico::contact::verdict::Verdict;
use mico::contact::Scene;
use mico::dsl::{DisjunctionLowering, LowerOptions};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `mico bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Backends, comma-separated, among `highs`, `bnb` and `race` (default: every compiled
    /// backend, then `race` when more than one is compiled).
    #[arg(long, value_delimiter = ',')]
    backends: Option<Vec<String>>,
    /// Folder of scene files (`*.toml`); default: the paper's problem set.
    #[arg(long)]
    scenes: Option<PathBuf>,
    /// Only the scenes with these names (comma-separated), from the folder.
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Runs per decided combination (median reported).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Per-solve time limit in seconds.
    #[arg(long, default_value_t = 20.0)]
    time_limit: f64,
    /// Relative gap of every solve (as `mico solve --gap`).
    #[arg(long, default_value_t = mico::backends::DEFAULT_REL_GAP)]
    gap: f64,
    /// Threads per backend of every solve (as `mico solve --threads`; a race runs each backend
    /// with this many) [default: `mico solve`'s for each backend: the machine's cores up to 2 for
    /// `bnb`, 1 for `highs` and for each entrant of a race]
    #[arg(long)]
    threads: Option<usize>,
    /// Torque formulations to compare, comma-separated among `body`, `paper`.
    #[arg(long, value_delimiter = ',', default_value = "body")]
    formulations: Vec<String>,
    /// Symmetry breaking to compare, comma-separated among `on`, `off`, `lex` (see `mico solve`).
    #[arg(long, value_delimiter = ',', default_value = "on", value_parser = parse_symmetry)]
    symmetry: Vec<Symmetry>,
    /// Lowerings of the CT3/CT7 disjunctions to compare, comma-separated among `bigm`, `hull`.
    #[arg(long, value_delimiter = ',', default_value = "bigm")]
    disjunctions: Vec<DisjunctionLowering>,
    #[command(flatten)]
    model: ModelArgs,
    /// Exact mode (refine and polish until verified or proven infeasible).
    #[arg(long)]
    exact: bool,
    /// Before solving each scene and formulation, print every derived big-M and every McCormick
    /// envelope's ranges (as `mico solve --print-bounds`).
    #[arg(long)]
    print_bounds: bool,
    /// Also write the table as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// The `bnb` settings (see `mico solve`).
    #[command(flatten)]
    bnb: BnbArgs,
}

/// The paper's problem set, shipped with the sources.
pub fn default_scenes_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/contact/scenes"))
}

struct Row {
    scene: String,
    formulation: &'static str,
    symmetry: &'static str,
    disjunctions: DisjunctionLowering,
    backend: &'static str,
    status: String,
    objective: Option<f64>,
    bound: Option<f64>,
    gap: Option<f64>,
    seconds: f64,
    nodes: u64,
    size: (usize, usize, usize),
    verifier: String,
    torque_residual: Option<f64>,
    rounds: u32,
    exact_bound: Option<f64>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        0.0
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// An error naming `flag` and the first item its list repeats (a repeat would run the same
/// combination twice); `show` prints an item.
fn no_repeats<T: PartialEq>(flag: &str, items: &[T], show: impl Fn(&T) -> String) -> Result<(), String> {
    match items.iter().enumerate().find(|(i, x)| items[..*i].contains(x)) {
        Some((_, x)) => Err(format!("{flag}: `{}` is listed twice", show(x))),
        None => Ok(()),
    }
}

pub fn run(a: Args) -> CliResult {
    if a.model.formulation.is_some() {
        return Err("`mico bench` compares formulations with --formulations (a list, e.g. body,paper); \
                    --formulation is `mico solve`'s"
            .into());
    }
    if let Some(csv) = &a.csv {
        check_output_path("--csv", csv)?;
    }
    no_repeats("--backends", a.backends.as_deref().unwrap_or_default(), String::clone)?;
    no_repeats("--only", a.only.as_deref().unwrap_or_default(), String::clone)?;
    no_repeats("--formulations", &a.formulations, String::clone)?;
    no_repeats("--symmetry", &a.symmetry, |x| x.name().to_string())?;
    // --gap and --threads checked before any work, as `mico solve` checks them
    validate_flags(&mico::backends::SolveOptions {
        rel_gap: a.gap,
        threads: a.threads.unwrap_or(1),
        ..PlanOptions::default().solve
    })?;
    no_repeats("--disjunctions", &a.disjunctions, ToString::to_string)?;
    let backends: Vec<BackendKind> = match &a.backends {
        Some(list) => list.iter().map(|s| s.parse()).collect::<Result<_, _>>()?,
        None => {
            let mut all = BackendKind::compiled();
            if all.len() > 1 {
                all.push(BackendKind::Race);
            }
            all
        }
    };
    if backends.is_empty() {
        return Err("no backend compiled in (build with --features highs and/or clarabel)".into());
    }
    let forms: Vec<TorqueForm> = a
        .formulations
        .iter()
        .map(|f| match f.as_str() {
            "body" => Ok(TorqueForm::Body),
            "paper" => Ok(TorqueForm::Paper),
            o => Err(format!("--formulations: `{o}` is not a formulation (expected body or paper)")),
        })
        .collect::<Result<_, _>>()?;
    if a.disjunctions.is_empty() {
        return Err("--disjunctions: expected at least one of bigm, hull".into());
    }
    if a.repeat == 0 {
        return Err("--repeat 0 is invalid: expected at least 1".into());
    }
    let dir = a.scenes.clone().unwrap_or_else(default_scenes_dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("--scenes `{}`: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!("--scenes `{}` holds no .toml scene", dir.display()).into());
    }
    let mut scenes: Vec<Scene> = Vec::new();
    // With --only, a file that does not load is an error only when it may be one of the named
    // scenes (its stem is named, or some named scene is not found); otherwise it is reported
    // and skipped, so one broken scene in a folder does not stop a bench of the others.
    let mut unloadable = Vec::new();
    for f in &files {
        match Scene::load(f) {
            Ok(s) => scenes.push(s),
            Err(e) if a.only.is_some() => unloadable.push((f, e)),
            Err(e) => return Err(e.into()),
        }
    }
    if let Some(only) = &a.only {
        for (f, e) in &unloadable {
            let named = f.file_stem().is_some_and(|s| only.iter().any(|n| s.to_string_lossy() == n.as_str()));
            if named {
                return Err(e.to_string().into());
            }
        }
        if let Some(missing) = only.iter().find(|n| !scenes.iter().any(|s| s.name() == n.as_str())) {
            // one of the files that do not load may hold it (a scene's `name` may differ from
            // its file's): say so
            let broken: Vec<String> = unloadable.iter().map(|(f, e)| format!("`{}`: {e}", f.display())).collect();
            let also = if broken.is_empty() {
                String::new()
            } else {
                format!("; these files do not load: {}", broken.join("; "))
            };
            return Err(format!("--only: no scene named `{missing}` in `{}`{also}", dir.display()).into());
        }
        for (f, e) in unloadable {
            eprintln!("warning: skipped `{}` (not named by --only), which does not load: {e}", f.display());
        }
        scenes.retain(|s| only.iter().any(|n| n == s.name()));
    }

    let total = (scenes.len() * backends.len() * forms.len() * a.symmetry.len() * a.disjunctions.len()) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed_precise} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut rows = Vec::new();
    for scene in &scenes {
        let mut combos = Vec::new();
        for &f in &forms {
            for &sym in &a.symmetry {
                for &d in &a.disjunctions {
                    combos.push((f, sym, d));
                }
            }
        }
        for &(form, symmetry, disj) in &combos {
            if a.print_bounds {
                let mut formulation = a.model.formulation_with(symmetry);
                formulation.torque = form;
                formulation.disjunctions = disj;
                let prepared = prepare(scene, &formulation, &LowerOptions::default())?;
                let table = bounds_report(&prepared.contact);
                bar.suspend(|| {
                    println!("== {} / {} / symmetry {} / {disj}", scene.name(), form_name(form), symmetry.name());
                    print!("{table}");
                });
            }
            for &backend in &backends {
                bar.set_message(format!(
                    "{} / {} / {} / {disj} / {}",
                    scene.name(),
                    form_name(form),
                    symmetry.name(),
                    backend
                ));
                let mut formulation = a.model.formulation_with(symmetry);
                formulation.torque = form;
                formulation.disjunctions = disj;
                // the planner's defaults, with the bench's time limit and bnb flags on top
                let mut opts = PlanOptions { backend, formulation, ..PlanOptions::default() };
                opts.solve.time_limit = time_limit(Some(a.time_limit))?;
                opts.solve.rel_gap = a.gap;
                opts.solve.threads = a.threads.unwrap_or_else(|| default_threads(backend));
                opts.solve.bnb = a.bnb.settings(opts.solve.bnb.clone());
                let run = |opts: &PlanOptions| -> Result<(Plan, f64, u32), Box<dyn std::error::Error>> {
                    // a race returns before its loser stops: no run may share the cores with it
                    mico::backends::race::join_stragglers();
                    if a.exact {
                        let e = plan_exact(scene, opts, &ExactOptions::default())?;
                        let decided = matches!(e.verdict, Verdict::Verified | Verdict::ProvenInfeasible);
                        let rounds = e.rounds;
                        let secs = e.seconds;
                        let mut p = e.plan;
                        p.solution.nodes = Some(e.nodes);
                        Ok((p, if decided { secs } else { -secs }, rounds))
                    } else {
                        let p = plan(scene, opts)?;
                        let secs = p.solution.solve_seconds;
                        let decided = p.solution.status.decided();
                        Ok((p, if decided { secs } else { -secs }, 0))
                    }
                };
                let (first, t0, rounds) = run(&opts)?;
                let mut times = vec![t0.abs()];
                if t0 >= 0.0 {
                    for _ in 1..a.repeat {
                        times.push(run(&opts)?.1.abs());
                    }
                }
                let s = &first.solution;
                let verifier = s.verdict.clone().unwrap_or_else(|| "-".into());
                let torque_residual = first.verification.as_ref().map(|v| v.worst_torque_residual());
                rows.push(Row {
                    scene: scene.name().to_string(),
                    formulation: form_name(form),
                    symmetry: symmetry.name(),
                    disjunctions: disj,
                    backend: backend.name(),
                    status: s.status.as_str().to_string(),
                    objective: s.objective,
                    bound: s.bound,
                    gap: s.gap,
                    seconds: median(times),
                    nodes: s.nodes.unwrap_or(0),
                    size: first.size,
                    verifier,
                    torque_residual,
                    rounds,
                    exact_bound: s.exact_bound,
                });
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    let m = &a.model;
    let on_off = |b: bool| if b { "on" } else { "off" };
    println!(
        "model: mccormick {}, pieces {}, cost {}, priorities {}, force hull {}, force cost {}, reach {}, torque hull {}, region cuts {}, transition cuts {}",
        format!("{:?}", m.mccormick).to_lowercase(),
        m.pieces.map_or_else(|| "from the scene".to_string(), |p| p.to_string()),
        m.cost,
        on_off(m.priorities),
        on_off(m.force_hull),
        m.force_cost,
        on_off(m.reach),
        on_off(m.torque_hull),
        on_off(m.region_cuts),
        on_off(m.transition_cuts)
    );
    println!("{}", a.bnb.describe(PlanOptions::default().solve.bnb));
    let threads = match a.threads {
        Some(k) => format!("{k} thread(s) per backend"),
        None => {
            let each: Vec<String> = backends.iter().map(|&b| format!("{} {}", b.name(), default_threads(b))).collect();
            format!("thread(s) per backend as `mico solve`'s defaults ({})", each.join(", "))
        }
    };
    println!("relative gap {:e}, {threads}", a.gap);
    print!("{}", table(&rows, a.repeat, a.time_limit));
    if let Some(p) = &a.csv {
        std::fs::write(p, csv(&rows)).map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn form_name(f: TorqueForm) -> &'static str {
    match f {
        TorqueForm::Body => "body",
        TorqueForm::Paper => "paper",
    }
}

fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.5e}")).unwrap_or_else(|| "-".into())
}

fn table(rows: &[Row], repeat: usize, limit: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "median of {repeat} runs for decided solves; per-solve time limit {limit} s");
    let _ = writeln!(
        s,
        "{:<31} {:<5} {:<4} {:<4} {:<5} {:<10} {:>12} {:>12} {:>8} {:>8} {:>7} {:<17} {:>9} {:>6} {:>12}",
        "scene",
        "form",
        "sym",
        "disj",
        "back",
        "status",
        "objective",
        "bound",
        "gap",
        "time s",
        "nodes",
        "verdict",
        "torque",
        "rounds",
        "exact bound"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<31} {:<5} {:<4} {:<4} {:<5} {:<10} {:>12} {:>12} {:>8} {:>8.3} {:>7} {:<17} {:>9} {:>6} {:>12}",
            r.scene,
            r.formulation,
            r.symmetry,
            r.disjunctions.to_string(),
            r.backend,
            r.status,
            num(r.objective),
            num(r.bound),
            r.gap.map(|g| format!("{g:.1e}")).unwrap_or_else(|| "-".into()),
            r.seconds,
            r.nodes,
            r.verifier,
            r.torque_residual.map(|v| format!("{v:.1e}")).unwrap_or_else(|| "-".into()),
            r.rounds,
            num(r.exact_bound),
        );
    }
    s
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,formulation,symmetry,disjunctions,backend,status,objective,bound,gap,median_seconds,nodes,columns,integers,rows,verdict,worst_torque_residual,refinement_rounds,exact_bound\n",
    );
    let o = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.scene,
            r.formulation,
            r.symmetry,
            r.disjunctions,
            r.backend,
            r.status,
            o(r.objective),
            o(r.bound),
            o(r.gap),
            r.seconds,
            r.nodes,
            r.size.0,
            r.size.1,
            r.size.2,
            r.verifier,
            o(r.torque_residual),
            r.rounds,
            o(r.exact_bound)
        );
    }
    s
}
