//! HiGHS callbacks: collecting the improving MIP solutions of a run (the outer approximation
//! refines its cuts at all of them, not only at the final one), forwarding MIP progress to
//! the user's [`ProgressCallback`] while HiGHS runs, and stopping a run when the caller's
//! interrupt is raised, and publishing each improving solution to the race's exchange of
//! incumbents ([`crate::exchange`]) the moment HiGHS finds it.
//!
//! The state lives in a `Box<Mutex<_>>` owned by the [`super::driver::Highs`] it is registered
//! with, so its address is stable for as long as HiGHS may call back. The trampoline never
//! panics across the C boundary: it ignores null pointers and a poisoned lock, and runs the
//! user's callback under `catch_unwind`.

use crate::exchange::IncumbentExchange;
use crate::{Progress, ProgressCallback};
use highs_sys::{HighsCallbackDataIn, HighsCallbackDataOut, HighsInt};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Forwarding MIP progress to the user's callback, at most every `every`.
pub(crate) struct ProgressHook {
    /// The user's callback.
    pub callback: ProgressCallback,
    /// When the whole solve started.
    pub started: Instant,
    /// Minimum time between two calls.
    pub every: Duration,
    /// When it was last called.
    pub last: Option<Instant>,
    /// Nodes of earlier runs of the same solve.
    pub nodes_before: u64,
    /// HiGHS's objective scale (values are divided by it).
    pub scale: f64,
    /// `+1` for a minimisation model, `−1` for a maximisation one (HiGHS minimises).
    pub sign: f64,
    /// The incumbent to report, in minimisation form, when HiGHS's own is not the true
    /// objective (the outer approximation's best true cost); `None` reports HiGHS's.
    pub incumbent_override: Option<f64>,
    /// True when HiGHS's primal bound is not the true objective (outer approximation).
    pub surrogate: bool,
    /// A bound from earlier rounds, in minimisation form.
    pub bound_floor: Option<f64>,
}

/// What the callbacks of one HiGHS instance collect or forward.
#[derive(Default)]
pub(crate) struct CallbackState {
    /// Improving MIP solutions of the current run (all HiGHS columns), newest last.
    pub solutions: Vec<Vec<f64>>,
    /// Most solutions kept per run (the newest are kept).
    pub max_solutions: usize,
    /// Progress forwarding, when the user asked for it.
    pub progress: Option<ProgressHook>,
    /// The caller's stop signal ([`crate::SolveOptions::interrupt`]): an interrupt callback
    /// asks HiGHS to stop once it holds `true`.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Where improving solutions are published, with the number of leading HiGHS columns that
    /// are the form's.
    pub exchange: Option<(Arc<IncumbentExchange>, usize)>,
}

impl CallbackState {
    fn on_improving_solution(&mut self, out: &HighsCallbackDataOut) {
        if out.mip_solution.is_null() || out.mip_solution_size <= 0 {
            return;
        }
        let len = usize::try_from(out.mip_solution_size).unwrap_or(0);
        // SAFETY: HiGHS passes `mip_solution_size` values at `mip_solution`, valid for the call.
        let sol = unsafe { std::slice::from_raw_parts(out.mip_solution, len) };
        if let Some((ex, cols)) = &self.exchange {
            if *cols <= len {
                // the exchange checks the point against the form and keeps it only if better;
                // nothing may unwind into HiGHS
                let point = &sol[..*cols];
                let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| ex.publish(point, super::NAME)));
            }
        }
        if self.max_solutions == 0 {
            return;
        }
        if self.solutions.len() >= self.max_solutions {
            self.solutions.remove(0);
        }
        self.solutions.push(sol.to_vec());
    }

    fn on_interrupt(&mut self, out: &HighsCallbackDataOut) {
        let Some(hook) = self.progress.as_mut() else { return };
        let now = Instant::now();
        if hook.last.is_some_and(|t| now.duration_since(t) < hook.every) {
            return;
        }
        hook.last = Some(now);
        let finite = |v: f64| v.is_finite().then_some(v / hook.scale);
        let highs_incumbent = if hook.surrogate { None } else { finite(out.mip_primal_bound) };
        let incumbent = hook.incumbent_override.or(highs_incumbent);
        let bound = match (finite(out.mip_dual_bound), hook.bound_floor) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        let progress = Progress {
            nodes: hook.nodes_before + u64::try_from(out.mip_node_count).unwrap_or(0),
            open: 0,
            incumbent: incumbent.map(|v| hook.sign * v),
            bound: bound.map(|v| hook.sign * v),
            seconds: hook.started.elapsed().as_secs_f64(),
        };
        let cb = &hook.callback;
        // A panicking user callback must not unwind into HiGHS.
        let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| cb(&progress)));
    }
}

/// The C trampoline registered with `Highs_setCallback`; `user` is a `*const Mutex<CallbackState>`.
pub(crate) unsafe extern "C" fn trampoline(
    kind: c_int,
    _message: *const c_char,
    out: *const HighsCallbackDataOut,
    input: *mut HighsCallbackDataIn,
    user: *mut c_void,
) {
    if user.is_null() || out.is_null() {
        return;
    }
    // SAFETY: `user` is the address of the boxed state owned by the Highs wrapper, alive while
    // HiGHS runs; `out` is valid for the duration of the call.
    let (state, out) = unsafe { (&*(user as *const Mutex<CallbackState>), &*out) };
    let Ok(mut st) = state.lock() else { return };
    let kind = kind as HighsInt;
    match kind {
        highs_sys::kHighsCallbackMipImprovingSolution => st.on_improving_solution(out),
        highs_sys::kHighsCallbackMipInterrupt => st.on_interrupt(out),
        _ => {}
    }
    let interrupt_kind = matches!(
        kind,
        highs_sys::kHighsCallbackMipInterrupt
            | highs_sys::kHighsCallbackSimplexInterrupt
            | highs_sys::kHighsCallbackIpmInterrupt
            | highs_sys::kHighsCallbackQpInterrupt
    );
    if interrupt_kind && !input.is_null() && st.interrupt.as_ref().is_some_and(|f| f.load(Ordering::Relaxed)) {
        // SAFETY: HiGHS passes a valid `data_in` to its interrupt callbacks, for the call.
        unsafe { (*input).user_interrupt = 1 };
    }
}
