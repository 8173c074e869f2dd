//! A small safe layer over the HiGHS C API (`highs-sys`) for what the `highs` crate does not
//! expose on a built [`highs::Model`]: adding rows over existing columns (the crate's `Col`
//! handles cannot be made for columns good_lp created), changing row bounds, the objective
//! offset, sparse MIP starts, reading info values by type (`mip_node_count` is an `int64` info),
//! reading the model status without the crate's panicking conversion (HiGHS 1.16 has statuses
//! the crate's enum does not know), and resetting the per-thread scheduler when the thread count
//! changes.
//!
//! Every function here checks lengths and index ranges before handing pointers to HiGHS, and
//! turns a HiGHS error status into [`BackendError::Solver`].

use super::callback::{trampoline, CallbackState};
use crate::BackendError;
use highs_sys::HighsInt;
use std::cell::Cell;
use std::ffi::CStr;
use std::os::raw::c_void;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// The backend's name, for errors.
const BACKEND: &str = "highs";

thread_local! {
    /// Thread count of the HiGHS scheduler owned by this OS thread (0: none started by us).
    /// HiGHS 1.16 keeps one scheduler per calling thread and refuses to run when the `threads`
    /// option differs from it, so the scheduler is reset when the count changes.
    static SCHEDULER_THREADS: Cell<usize> = const { Cell::new(0) };
}

/// The HiGHS status code of a failed call (`kHighsStatusError`).
const STATUS_ERROR: HighsInt = highs_sys::STATUS_ERROR;

fn solver_error(detail: String) -> BackendError {
    BackendError::Solver { backend: BACKEND, detail }
}

fn to_highs_int(value: usize, what: &str) -> Result<HighsInt, BackendError> {
    HighsInt::try_from(value).map_err(|_| solver_error(format!("{what} = {value} does not fit HiGHS's integer type")))
}

fn check(status: HighsInt, call: &str) -> Result<(), BackendError> {
    if status == STATUS_ERROR {
        Err(solver_error(format!("{call} returned an error status")))
    } else {
        Ok(())
    }
}

/// A HiGHS instance, owned through the `highs` crate's [`highs::Model`] (which destroys it on
/// drop), driven through the C API.
pub(crate) struct Highs {
    /// The instance. Fields drop in declaration order, so the model (and with it the pointer
    /// HiGHS holds to `callbacks`) goes first.
    model: highs::Model,
    /// Callback state, registered with HiGHS by [`Highs::enable_callbacks`].
    callbacks: Option<Box<Mutex<CallbackState>>>,
}

impl std::fmt::Debug for Highs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Highs").field("cols", &self.num_cols()).field("rows", &self.num_rows()).finish()
    }
}

impl Highs {
    /// Wraps a built model (as returned by good_lp's `HighsProblem::try_into_inner`).
    pub(crate) fn new(model: highs::Model) -> Self {
        Highs { model, callbacks: None }
    }

    /// Registers the callback trampoline with HiGHS (once) and starts the callbacks asked
    /// for: collecting improving MIP solutions, forwarding MIP progress.
    pub(crate) fn enable_callbacks(&mut self, collect: bool, progress: bool) -> Result<(), BackendError> {
        if self.callbacks.is_none() {
            let state = Box::new(Mutex::new(CallbackState::default()));
            let user = &*state as *const Mutex<CallbackState> as *mut c_void;
            // SAFETY: live instance; `user` points into the box stored in `self`, which
            // outlives every run of this instance (the model is dropped first).
            check(
                unsafe { highs_sys::Highs_setCallback(self.mut_ptr(), Some(trampoline), user) },
                "Highs_setCallback",
            )?;
            self.callbacks = Some(state);
        }
        let kinds = [
            (collect, highs_sys::kHighsCallbackMipImprovingSolution),
            (progress, highs_sys::kHighsCallbackMipInterrupt),
        ];
        for (on, kind) in kinds {
            if on {
                // SAFETY: live instance.
                check(unsafe { highs_sys::Highs_startCallback(self.mut_ptr(), kind) }, "Highs_startCallback")?;
            }
        }
        Ok(())
    }

    /// Registers the trampoline (once) and starts the interrupt callbacks of every kind of run
    /// (MIP, simplex, interior point, QP): once `flag` holds `true`, HiGHS stops at its next
    /// callback (a MIP only at its limit checks, which its presolve and node LPs do not make).
    pub(crate) fn enable_interrupt(&mut self, flag: Option<Arc<AtomicBool>>) -> Result<(), BackendError> {
        self.enable_callbacks(false, false)?;
        self.with_callbacks(|st| st.interrupt = flag);
        let kinds = [
            highs_sys::kHighsCallbackMipInterrupt,
            highs_sys::kHighsCallbackSimplexInterrupt,
            highs_sys::kHighsCallbackIpmInterrupt,
            highs_sys::kHighsCallbackQpInterrupt,
        ];
        for kind in kinds {
            // SAFETY: live instance.
            check(unsafe { highs_sys::Highs_startCallback(self.mut_ptr(), kind) }, "Highs_startCallback")?;
        }
        Ok(())
    }

    /// Runs `f` on the callback state, when callbacks are enabled (`None` otherwise, or when
    /// a callback panicked while holding it).
    pub(crate) fn with_callbacks<R>(&self, f: impl FnOnce(&mut CallbackState) -> R) -> Option<R> {
        let state = self.callbacks.as_ref()?;
        let mut guard = state.lock().ok()?;
        Some(f(&mut guard))
    }

    fn ptr(&self) -> *const c_void {
        self.model.as_ptr()
    }

    fn mut_ptr(&mut self) -> *mut c_void {
        self.model.as_mut_ptr()
    }

    /// Number of columns.
    pub(crate) fn num_cols(&self) -> usize {
        // SAFETY: the pointer is a live Highs instance owned by `self.model`.
        let n = unsafe { highs_sys::Highs_getNumCol(self.ptr()) };
        usize::try_from(n).unwrap_or(0)
    }

    /// Column indices as HiGHS integers, each checked against the model's column count.
    fn column_indices(&self, idx: &[usize]) -> Result<Vec<HighsInt>, BackendError> {
        let n = self.num_cols();
        idx.iter()
            .map(
                |&j| {
                    if j < n {
                        to_highs_int(j, "column")
                    } else {
                        Err(solver_error(format!("column {j} out of range")))
                    }
                },
            )
            .collect()
    }

    /// Number of rows.
    pub(crate) fn num_rows(&self) -> usize {
        // SAFETY: as above.
        let n = unsafe { highs_sys::Highs_getNumRow(self.ptr()) };
        usize::try_from(n).unwrap_or(0)
    }

    /// Sets an option, naming it in the error when HiGHS rejects it.
    pub(crate) fn set_option<V: highs::HighsOptionValue + std::fmt::Debug + Copy>(
        &mut self,
        name: &str,
        value: V,
    ) -> Result<(), BackendError> {
        self.model
            .try_set_option(name, value)
            .map_err(|_| solver_error(format!("HiGHS rejected option `{name}` = {value:?}")))
    }

    /// Sets the constant added to the objective (so HiGHS's relative gaps and logs are in the
    /// model's units).
    pub(crate) fn set_objective_offset(&mut self, offset: f64) -> Result<(), BackendError> {
        // SAFETY: live instance.
        check(unsafe { highs_sys::Highs_changeObjectiveOffset(self.mut_ptr(), offset) }, "Highs_changeObjectiveOffset")
    }

    /// Changes the bounds of an existing row.
    pub(crate) fn change_row_bounds(&mut self, row: usize, lb: f64, ub: f64) -> Result<(), BackendError> {
        if row >= self.num_rows() {
            return Err(solver_error(format!("row {row} out of range")));
        }
        let r = to_highs_int(row, "row")?;
        // SAFETY: live instance, index checked.
        check(unsafe { highs_sys::Highs_changeRowBounds(self.mut_ptr(), r, lb, ub) }, "Highs_changeRowBounds")
    }

    /// Changes the bounds of an existing column.
    pub(crate) fn change_col_bounds(&mut self, col: usize, lb: f64, ub: f64) -> Result<(), BackendError> {
        if col >= self.num_cols() {
            return Err(solver_error(format!("column {col} out of range")));
        }
        let c = to_highs_int(col, "column")?;
        // SAFETY: live instance, index checked.
        check(unsafe { highs_sys::Highs_changeColBounds(self.mut_ptr(), c, lb, ub) }, "Highs_changeColBounds")
    }

    /// Sets every column's cost.
    pub(crate) fn set_costs(&mut self, costs: &[f64]) -> Result<(), BackendError> {
        let n = self.num_cols();
        if costs.len() != n {
            return Err(solver_error(format!("{} costs for {n} columns", costs.len())));
        }
        if n == 0 {
            return Ok(());
        }
        let last = to_highs_int(n - 1, "column")?;
        // SAFETY: live instance; `costs` has exactly `n` entries, for columns 0..=last.
        check(
            unsafe { highs_sys::Highs_changeColsCostByRange(self.mut_ptr(), 0, last, costs.as_ptr()) },
            "Highs_changeColsCostByRange",
        )
    }

    /// Adds a row `lb ≤ Σ val·x[idx] ≤ ub` over existing columns; returns its index.
    pub(crate) fn add_row(&mut self, lb: f64, ub: f64, idx: &[usize], val: &[f64]) -> Result<usize, BackendError> {
        if idx.len() != val.len() {
            return Err(solver_error("row index and value lengths differ".into()));
        }
        let index = self.column_indices(idx)?;
        let nnz = to_highs_int(index.len(), "row length")?;
        // SAFETY: live instance; `index` and `val` both have `nnz` entries, indices in range.
        check(
            unsafe { highs_sys::Highs_addRow(self.mut_ptr(), lb, ub, nnz, index.as_ptr(), val.as_ptr()) },
            "Highs_addRow",
        )?;
        Ok(self.num_rows() - 1)
    }

    /// Passes the Hessian of `½ xᵀHx` given as its upper triangle `(i, j, h)` with `i ≤ j`
    /// (HiGHS wants the lower triangle column-wise: entry `(j, i)` in column `i`).
    pub(crate) fn pass_hessian(&mut self, upper: &[(usize, usize, f64)]) -> Result<(), BackendError> {
        let n = self.num_cols();
        let mut columns: Vec<Vec<(HighsInt, f64)>> = vec![Vec::new(); n];
        for &(i, j, h) in upper {
            let (i, j) = if i <= j { (i, j) } else { (j, i) };
            if j >= n {
                return Err(solver_error(format!("Hessian entry ({i}, {j}) out of range")));
            }
            if h != 0.0 {
                columns[i].push((to_highs_int(j, "Hessian row")?, h));
            }
        }
        for c in &mut columns {
            c.sort_by_key(|e| e.0);
        }
        self.model
            .try_pass_hessian(highs::HessianFormat::Triangular, columns)
            .map_err(|e| solver_error(format!("passing the Hessian: {e}")))
    }

    /// Sets a complete primal starting point (one value per column).
    pub(crate) fn set_solution(&mut self, x: &[f64]) -> Result<(), BackendError> {
        if x.len() != self.num_cols() {
            return Err(solver_error(format!("start has {} values for {} columns", x.len(), self.num_cols())));
        }
        // SAFETY: live instance; `x` has one value per column; the other arrays are null.
        check(
            unsafe {
                highs_sys::Highs_setSolution(
                    self.mut_ptr(),
                    x.as_ptr(),
                    std::ptr::null(),
                    std::ptr::null(),
                    std::ptr::null(),
                )
            },
            "Highs_setSolution",
        )
    }

    /// Sets a partial primal starting point; HiGHS completes it (fixing the integer columns given
    /// and solving for the rest).
    pub(crate) fn set_sparse_solution(&mut self, idx: &[usize], val: &[f64]) -> Result<(), BackendError> {
        if idx.len() != val.len() {
            return Err(solver_error("start index and value lengths differ".into()));
        }
        let index = self.column_indices(idx)?;
        let count = to_highs_int(index.len(), "start length")?;
        // SAFETY: live instance; both arrays have `count` entries, indices in range.
        check(
            unsafe { highs_sys::Highs_setSparseSolution(self.mut_ptr(), count, index.as_ptr(), val.as_ptr()) },
            "Highs_setSparseSolution",
        )
    }

    /// Runs HiGHS once (clocks zeroed first, so `time_limit` counts from this call). Returns
    /// `Ok(false)` when HiGHS returned an error status (the model status then says why).
    pub(crate) fn run(&mut self, threads: usize) -> Result<bool, BackendError> {
        let previous = SCHEDULER_THREADS.with(Cell::get);
        if previous != 0 && previous != threads {
            // SAFETY: called from the owning thread, outside any HiGHS run.
            unsafe { highs_sys::Highs_resetThreadScheduler(0) };
        }
        SCHEDULER_THREADS.with(|c| c.set(threads));
        // SAFETY: live instance.
        check(unsafe { highs_sys::Highs_zeroAllClocks(self.ptr()) }, "Highs_zeroAllClocks")?;
        // SAFETY: live instance.
        let status = unsafe { highs_sys::Highs_run(self.mut_ptr()) };
        Ok(status != STATUS_ERROR)
    }

    /// The raw HiGHS model status (`kHighsModelStatus*`).
    pub(crate) fn model_status(&self) -> HighsInt {
        // SAFETY: live instance.
        unsafe { highs_sys::Highs_getModelStatus(self.ptr()) }
    }

    /// True when HiGHS holds a feasible primal solution.
    pub(crate) fn has_primal_solution(&self) -> bool {
        self.int_info(c"primal_solution_status") == Some(i64::from(highs_sys::SOLUTION_STATUS_FEASIBLE))
    }

    /// Primal column values of the current solution, when there is one.
    pub(crate) fn col_values(&self) -> Option<Vec<f64>> {
        // `primal_solution_status` is NONE when no values exist (and getSolution would fail).
        let status = self.int_info(c"primal_solution_status")?;
        if status == i64::from(highs_sys::SOLUTION_STATUS_NONE) {
            return None;
        }
        let n = self.num_cols();
        let mut x = vec![0.0; n];
        // SAFETY: live instance; HiGHS writes `num_col` values into `x`, which has that length
        // (the solution was produced for the current model); the other outputs are null.
        let status = unsafe {
            highs_sys::Highs_getSolution(
                self.ptr(),
                x.as_mut_ptr(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
        (status != STATUS_ERROR).then_some(x)
    }

    /// The objective value of the current solution (offset included).
    pub(crate) fn objective_value(&self) -> f64 {
        // SAFETY: live instance.
        unsafe { highs_sys::Highs_getObjectiveValue(self.ptr()) }
    }

    /// A `double` info value, `None` when unknown or not valid.
    pub(crate) fn double_info(&self, name: &CStr) -> Option<f64> {
        let mut v = f64::NAN;
        // SAFETY: live instance; `name` is NUL-terminated; `v` is a valid out pointer.
        let status = unsafe { highs_sys::Highs_getDoubleInfoValue(self.ptr(), name.as_ptr(), &mut v) };
        (status == highs_sys::STATUS_OK && !v.is_nan()).then_some(v)
    }

    /// A `HighsInt` info value, widened, `None` when unknown or not valid.
    pub(crate) fn int_info(&self, name: &CStr) -> Option<i64> {
        let mut v: HighsInt = 0;
        // SAFETY: as above.
        let status = unsafe { highs_sys::Highs_getIntInfoValue(self.ptr(), name.as_ptr(), &mut v) };
        (status == highs_sys::STATUS_OK).then_some(i64::from(v))
    }

    /// An `int64` info value (e.g. `mip_node_count`), `None` when unknown or not valid.
    pub(crate) fn int64_info(&self, name: &CStr) -> Option<i64> {
        let mut v: i64 = 0;
        // SAFETY: as above.
        let status = unsafe { highs_sys::Highs_getInt64InfoValue(self.ptr(), name.as_ptr(), &mut v) };
        (status == highs_sys::STATUS_OK).then_some(v)
    }

    /// Simplex + interior-point + crossover + QP + PDLP iterations of the last run.
    pub(crate) fn iterations(&self) -> u64 {
        [
            c"simplex_iteration_count",
            c"ipm_iteration_count",
            c"crossover_iteration_count",
            c"qp_iteration_count",
            c"pdlp_iteration_count",
        ]
        .iter()
        .filter_map(|n| self.int_info(n))
        .filter(|&v| v > 0)
        .map(|v| v as u64)
        .sum()
    }

    /// Branch-and-bound nodes of the last run (0 for an LP or QP).
    pub(crate) fn nodes(&self) -> u64 {
        self.int64_info(c"mip_node_count").filter(|&v| v > 0).map_or(0, |v| v as u64)
    }

    /// The MIP dual bound of the last run (offset included), when finite.
    pub(crate) fn mip_dual_bound(&self) -> Option<f64> {
        self.double_info(c"mip_dual_bound").filter(|v| v.is_finite())
    }
}
