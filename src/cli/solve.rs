//! `mico solve SCENE.toml [--backend highs|bnb] [--time-limit S] [--gap G] [--json OUT.json]
//! [--svg OUT.svg] [--animation OUT.svg] [--write-mps OUT.mps] [--write-lp OUT.lp]
//! [--symmetry on|off|lex] [--priorities on|off] [--force-hull on|off] [--torque-hull on|off]
//! [--disjunctions bigm|hull] [--print-bounds]`

use super::solver_args::{check_output_path, print_notes, print_race_lines, SolverArgs};
use super::CliResult;
use mico::contact::exact::{plan_exact, ExactOptions};
use mico::contact::formulation::{
    torque_hull_table, ContactModel, CostTerms, ForceCost, FormulationOptions, SymmetryOrder, TorqueForm,
};
use mico::contact::planner::{prepare, solve_prepared, tighten_prepared, PlanOptions};
use mico::contact::tighten::Tightening;
use mico::contact::verdict::Verdict;
use mico::contact::{render, Scene};
use mico::dsl::io::{write_lp, write_mps};
use mico::dsl::lower::report::bounds_table;
use mico::dsl::{lower, DisjunctionLowering, LowerOptions, McCormickForm};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Options shared by `solve` and `bench` for building the model.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// Torque form: `body` (one sign-definite product per finger; the default) or `paper`
    /// (CT8–CT9 in the world frame, two products split at zero). `mico bench` takes a list,
    /// `--formulations`, instead.
    #[arg(long, value_parser = parse_torque)]
    pub formulation: Option<TorqueForm>,
    /// McCormick cell selection: `hull` or `bigm`.
    #[arg(long, default_value = "hull", value_parser = parse_mccormick)]
    pub mccormick: McCormickForm,
    /// Cost terms, comma-separated among `force`, `acceleration`, `margin`, each at most once;
    /// or `none` (none of the three: with the scene's `environment_force` weight at 0, as in the
    /// problem set, any feasible plan is optimal).
    #[arg(long, default_value = "force,acceleration,margin")]
    pub cost: CostTerms,
    /// Override the scene's number of McCormick pieces (1 to 64).
    #[arg(long, value_parser = parse_pieces)]
    pub pieces: Option<usize>,
    /// Branching priorities on the binaries (facets, then regions, then McCormick cells):
    /// `on` or `off`. Only the `bnb` backend uses them; HiGHS takes none.
    #[arg(long, default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub priorities: bool,
    /// Force hull: the force limit and the friction margin written per facet, scaled by the
    /// facet's binary (`on`), or only on the finger's total force as in the paper (`off`). Exact
    /// at integer points either way; `on` is the tighter relaxation.
    #[arg(long, default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub force_hull: bool,
    /// Force term of the cost: `total` (each finger's `‖λ‖²`, as in the paper), `facet`
    /// (`Σ_f ‖λ_f‖²`, on/off squares of the contact binaries; equal at integer points, and both
    /// backends relax them by their perspective: HiGHS by tangent cuts, `bnb` by cones) or
    /// `auto` (`facet` on every backend that uses the perspective, which both do).
    #[arg(long, default_value_t = ForceCost::default())]
    pub force_cost: ForceCost,
    /// Reach bounds: finger positions within the free space at each step, contact parameters
    /// within the reachable part of each facet, unreachable facets off (`on`), or the workspace
    /// box and the whole facet (`off`).
    #[arg(long, default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub reach: bool,
    /// Torque hull, with the body-frame torque: each facet's share of the product `s·L` also
    /// within its own McCormick envelope, scaled by the facet's binary (`on`), or only the
    /// envelope of each finger's total product (`off`). A tighter relaxation of the same
    /// torque, not an exact reformulation: its optimum can be higher and its plan closer to the
    /// physics. Ignored with `--formulation paper`.
    #[arg(long, default_value = "off", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub torque_hull: bool,
    /// Region cuts: a finger's facet binary at most the sum of the free-space regions that hold
    /// the facet's contact range at that step and, sticking, one step later (`on`), or not
    /// written (`off`). Implied by CT3, CT5 and CT7 at every integer point: the same optima, a
    /// tighter relaxation.
    #[arg(long, default_value = "on", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub region_cuts: bool,
    /// Transition cuts: a finger on a facet at one step is on no facet apart from it one step
    /// later (`on`), or not written (`off`). Implied by CT5 at every integer point: the same
    /// optima, a tighter relaxation.
    #[arg(long, default_value = "off", value_parser = parse_on_off, action = clap::ArgAction::Set)]
    pub transition_cuts: bool,
}

/// `--print-bounds`' text for a prepared model (`solve` and `bench`): the lowering's big-M and
/// McCormick tables, then the torque hull's shares when the model has them. `prepare` keeps
/// only the standard form, so the model is lowered again for the lowering's records (cheap).
pub(super) fn bounds_report(contact: &ContactModel) -> String {
    let mut report = match lower(&contact.model, &LowerOptions::default()) {
        Ok(l) => bounds_table(&l),
        Err(e) => format!("bounds: not derived, lowering stopped: {e}\n"),
    };
    report += &torque_hull_table(contact).unwrap_or_default();
    report
}

/// `--pieces`: 1 to [`mico::contact::scene::MAX_MCCORMICK_PIECES`].
fn parse_pieces(s: &str) -> Result<usize, String> {
    let max = mico::contact::scene::MAX_MCCORMICK_PIECES;
    match s.parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        _ => Err(format!("`{s}`: expected a number of pieces between 1 and {max}")),
    }
}

/// `on` / `off`.
pub fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("`{s}`: expected `on` or `off`")),
    }
}

/// A `--symmetry` value: `None` for off, else the order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Symmetry(pub Option<SymmetryOrder>);

/// `--symmetry`: `off`, `on` (fingers ordered by their facet at the first step) or `lex`
/// (also lexicographically over the first steps).
pub fn parse_symmetry(s: &str) -> Result<Symmetry, String> {
    match s {
        "off" => Ok(Symmetry(None)),
        "on" => Ok(Symmetry(Some(SymmetryOrder::FirstStep))),
        "lex" => Ok(Symmetry(Some(SymmetryOrder::Lexicographic))),
        _ => Err(format!("`{s}`: expected `on`, `off` or `lex`")),
    }
}

impl Symmetry {
    /// The name `--symmetry` takes for this choice.
    pub fn name(self) -> &'static str {
        match self.0 {
            None => "off",
            Some(SymmetryOrder::FirstStep) => "on",
            Some(SymmetryOrder::Lexicographic) => "lex",
        }
    }
}

fn parse_torque(s: &str) -> Result<TorqueForm, String> {
    match s {
        "body" => Ok(TorqueForm::Body),
        "paper" => Ok(TorqueForm::Paper),
        _ => Err(format!("`{s}`: expected `body` or `paper`")),
    }
}

fn parse_mccormick(s: &str) -> Result<McCormickForm, String> {
    match s {
        "hull" => Ok(McCormickForm::Hull),
        "bigm" => Ok(McCormickForm::BigM),
        _ => Err(format!("`{s}`: expected `hull` or `bigm`")),
    }
}

impl ModelArgs {
    /// The formulation options these arguments describe.
    pub fn formulation(&self) -> FormulationOptions {
        FormulationOptions {
            torque: self.formulation.unwrap_or(TorqueForm::Body),
            mccormick_form: self.mccormick,
            pieces: self.pieces,
            cost: self.cost,
            branching_priorities: self.priorities,
            force_hull: self.force_hull,
            force_cost: self.force_cost,
            reach_bounds: self.reach,
            torque_hull: self.torque_hull,
            region_cuts: self.region_cuts,
            transition_cuts: self.transition_cuts,
            disjunctions: DisjunctionLowering::default(),
            ..FormulationOptions::default()
        }
    }

    /// The formulation options with a symmetry-breaking choice.
    pub fn formulation_with(&self, symmetry: Symmetry) -> FormulationOptions {
        FormulationOptions {
            symmetry_breaking: symmetry.0.is_some(),
            symmetry_order: symmetry.0.unwrap_or_default(),
            ..self.formulation()
        }
    }
}

/// Arguments of `mico solve`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    model: ModelArgs,
    /// Symmetry breaking between interchangeable fingers: `on` (ordered by their facet at the
    /// first step), `lex` (also lexicographically over the first steps) or `off`.
    #[arg(long, default_value = "on", value_parser = parse_symmetry)]
    symmetry: Symmetry,
    /// Before solving, print every derived big-M and every McCormick envelope's ranges (with
    /// `--torque-hull on`, each facet share's too).
    #[arg(long)]
    print_bounds: bool,
    /// Lowering of the facet (CT3) and region (CT7) disjunctions: `bigm` or `hull`.
    #[arg(long, default_value = "bigm")]
    disjunctions: DisjunctionLowering,
    /// Write the plan as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write an SVG storyboard of the plan.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Write an animated SVG of the plan (plays the steps).
    #[arg(long)]
    animation: Option<PathBuf>,
    /// Write the lowered model as MPS.
    #[arg(long)]
    write_mps: Option<PathBuf>,
    /// Write the lowered model as LP.
    #[arg(long)]
    write_lp: Option<PathBuf>,
    /// Exact mode: refine the McCormick envelopes (and polish) until the plan passes the verifier
    /// (`verified`) or the relaxation is infeasible (`proven_infeasible`); `undecided` at a limit.
    #[arg(long)]
    exact: bool,
    /// Exact mode: bilinear residual (N·m) above which an envelope is refined (default 1e-6).
    #[arg(long, requires = "exact")]
    tolerance: Option<f64>,
    /// Passes of bound tightening of the torque factors (OBBT over the facet cases; 0 turns it
    /// off). Exact mode: run when the first plan neither verifies nor polishes (default: the
    /// exact mode's, 2). Plain solve: run before the solve (default 0), usually a tighter
    /// relaxation, at the cost of its LPs (timed on their own line, not in `seconds`; the time
    /// limit applies to each pass and to the solve on their own).
    #[arg(long)]
    tighten_passes: Option<usize>,
}

/// The tightening's summary line and, with `--print-bounds`, every factor's bounds before and
/// after.
fn print_tightening(t: &Tightening, print_bounds: bool) {
    let narrowed = t.factors.iter().filter(|f| f.after != f.before).count();
    println!(
        "tightening {} LPs, {:.3} s: {narrowed} of {} torque factors narrowed{}",
        t.lps,
        t.seconds,
        t.factors.len(),
        t.infeasible.as_ref().map_or(String::new(), |w| format!("; infeasible: {w}"))
    );
    if print_bounds {
        for f in &t.factors {
            println!(
                "  {:<24} [{:.6e}, {:.6e}] -> [{:.6e}, {:.6e}]",
                f.name, f.before.0, f.before.1, f.after.0, f.after.1
            );
        }
    }
}

/// Checks the output paths before any work, and that `--write-mps` / `--write-lp` are not given
/// the other format's extension.
fn check_outputs(a: &Args) -> Result<(), String> {
    let outputs = [
        ("--json", &a.json),
        ("--svg", &a.svg),
        ("--animation", &a.animation),
        ("--write-mps", &a.write_mps),
        ("--write-lp", &a.write_lp),
    ];
    for (flag, path) in outputs {
        if let Some(p) = path {
            check_output_path(flag, p)?;
        }
    }
    let ext = |p: &Path| p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if let Some(p) = a.write_mps.as_deref().filter(|p| ext(p).as_deref() == Some("lp")) {
        return Err(format!("--write-mps `{}` writes MPS, but the path ends in .lp: use --write-lp", p.display()));
    }
    if let Some(p) = a.write_lp.as_deref().filter(|p| ext(p).as_deref() == Some("mps")) {
        return Err(format!("--write-lp `{}` writes LP, but the path ends in .mps: use --write-mps", p.display()));
    }
    Ok(())
}

fn create(path: &Path) -> Result<BufWriter<File>, String> {
    File::create(path).map(BufWriter::new).map_err(|e| format!("cannot create `{}`: {e}", path.display()))
}

pub fn run(a: Args) -> CliResult {
    let backend = a.solver.backend(mico::contact::planner::default_backend())?;
    let solve = a.solver.options(PlanOptions::default().solve, backend)?;
    check_outputs(&a)?;
    let defaults = ExactOptions::default();
    let tolerance = a.tolerance.unwrap_or(defaults.tolerance);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(format!("--tolerance {tolerance} is invalid: expected a positive number of N·m").into());
    }
    let tighten_passes = a.tighten_passes.unwrap_or(defaults.tighten_passes);
    let scene = Scene::load(&a.scene)?;
    let mut formulation = a.model.formulation_with(a.symmetry);
    formulation.disjunctions = a.disjunctions;
    let opts = PlanOptions { backend, solve, formulation, ..PlanOptions::default() };
    let preparing = std::time::Instant::now();
    let mut prepared = prepare(&scene, &opts.formulation.for_backend(opts.backend), &LowerOptions::default())?;
    let prepare_seconds = preparing.elapsed().as_secs_f64();
    // plain solve: tightened before anything is printed or written, which then shows the model solved
    let plain_tightening =
        if a.exact { None } else { tighten_prepared(&mut prepared, &opts, a.tighten_passes.unwrap_or(0))? };
    if let Some(t) = &plain_tightening {
        print_tightening(t, a.print_bounds);
    }
    if a.print_bounds {
        print!("{}", bounds_report(&prepared.contact));
    }
    if let Some(form) = &prepared.form {
        if let Some(p) = &a.write_mps {
            write_mps(form, create(p)?)?;
        }
        if let Some(p) = &a.write_lp {
            write_lp(form, create(p)?)?;
        }
    } else if a.write_mps.is_some() || a.write_lp.is_some() {
        eprintln!(
            "warning: --write-mps / --write-lp: nothing written: the model's bound propagation (or tightening) \
             proved the scene infeasible before a standard form was built"
        );
    }
    let (plan, exact) = if a.exact {
        let e = plan_exact(&scene, &opts, &ExactOptions { tolerance, tighten_passes, ..defaults })?;
        let summary = (e.verdict, e.rounds, e.seconds);
        if let Some(t) = &e.tightening {
            print_tightening(t, a.print_bounds);
        }
        (e.plan, Some(summary))
    } else {
        (solve_prepared(&scene, &prepared, &opts)?, None)
    };
    let s = &plan.solution;
    let fmt = |x: Option<f64>| x.map(|v| format!("{v:.6e}")).unwrap_or_else(|| "-".into());
    println!("scene      {}", scene.name());
    match (&prepared.form, &prepared.presolve_infeasible) {
        (None, Some(why)) if !a.exact => {
            // no backend ran: say what decided, instead of an empty model's size
            println!("backend    none (the model's bound propagation or tightening decided before any solve)");
            println!("reason     {why}");
        }
        _ => {
            println!("backend    {}", s.backend);
            println!("threads    {} per backend", opts.solve.threads);
            print_race_lines(&plan.report);
            println!("model      {} columns ({} integer), {} rows", plan.size.0, plan.size.1, plan.size.2);
        }
    }
    println!("status     {}", s.status.as_str());
    println!("objective  {}", fmt(s.objective));
    println!("bound      {}", fmt(s.bound));
    println!("gap        {}", fmt(s.gap));
    println!("nodes      {}", s.nodes.unwrap_or(0));
    println!("seconds    {:.3}", s.solve_seconds);
    // the time limit and `seconds` cover the solve; say what came before it (exact mode
    // prepares every round itself, inside its own total)
    if !a.exact {
        println!("prepare    {prepare_seconds:.3} s before the solve (reach bounds, formulation, lowering)");
    }
    println!("verdict    {}", s.verdict.as_deref().unwrap_or("-"));
    if let Some((_, rounds, seconds)) = exact {
        println!(
            "exact      {rounds} refinement round(s), {seconds:.3} s in all, exact bracket [{}, {}]",
            fmt(s.exact_bound),
            fmt(s.objective)
        );
    }
    if let Some(v) = &plan.verification {
        println!(
            "verifier   {} (worst torque residual {:.3e} N·m{})",
            if v.passed() { "passed" } else { "FAILED" },
            v.worst_torque_residual(),
            if !v.passed() && v.passed_up_to_relaxation() { ", within the McCormick relaxation" } else { "" }
        );
    }
    print_notes(&plan.report, a.solver.verbose);
    if let Some(p) = &a.json {
        std::fs::write(p, serde_json::to_string_pretty(s)?)
            .map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
    }
    let ro = render::RenderOptions::default();
    if let Some(p) = &a.svg {
        let svg = render::storyboard_svg(&scene, Some(s), &ro)?;
        std::fs::write(p, svg).map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
    }
    if let Some(p) = &a.animation {
        let svg = render::animation_svg(&scene, Some(s), &ro)?;
        std::fs::write(p, svg).map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
    }
    let decided = match exact {
        Some((verdict, _, _)) => matches!(verdict, Verdict::Verified | Verdict::ProvenInfeasible),
        None => s.status.decided(),
    };
    Ok(if decided { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
