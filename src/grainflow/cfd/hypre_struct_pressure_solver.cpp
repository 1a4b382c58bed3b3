#include "grainflow/cfd/hypre_struct_pressure_solver.hpp"

#include <HYPRE_utilities.h>

#include <algorithm>

#include "grainflow/core/error.hpp"
#include "grainflow/grid/for_each_cell.hpp"

namespace gf::cfd {

namespace {

// A PCG solver with the settings shared by the main path and the SMG fallback
// (two-norm residual, no relative-change test, logging for the iteration count).
HYPRE_StructSolver make_pcg(MPI_Comm comm, const PressureSolverConfig& c, int max_iter) {
  HYPRE_StructSolver pcg;
  HYPRE_StructPCGCreate(comm, &pcg);
  HYPRE_StructPCGSetTol(pcg, c.tol);
  HYPRE_StructPCGSetAbsoluteTol(pcg, c.abs_tol);
  HYPRE_StructPCGSetMaxIter(pcg, max_iter);
  HYPRE_StructPCGSetTwoNorm(pcg, 1);
  HYPRE_StructPCGSetRelChange(pcg, 0);
  HYPRE_StructPCGSetPrintLevel(pcg, c.print_level);
  HYPRE_StructPCGSetLogging(pcg, 1);
  return pcg;
}

void ensure_hypre_initialized() {
  static bool done = false;
  if (!done) {
    HYPRE_Init();
    done = true;
  }
}

// Stencil order: centre, then -x, +x, -y, +y (, -z, +z).
constexpr int kOffsets[7][3] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

}  // namespace

std::unique_ptr<PressureSolver> make_hypre_struct_solver(const parallel::Comm& comm,
                                                         const std::vector<grid::IndexBox>& local_boxes,
                                                         std::array<int, 3> global_shape,
                                                         std::array<bool, 3> periodic, int ndim,
                                                         const PressureSolverConfig& config) {
  return std::make_unique<HypreStructPressureSolver>(comm, local_boxes, global_shape, periodic, ndim, config);
}

HypreStructPressureSolver::HypreStructPressureSolver(const parallel::Comm& comm,
                                                     const std::vector<grid::IndexBox>& local_boxes,
                                                     std::array<int, 3> global_shape,
                                                     std::array<bool, 3> periodic, int ndim,
                                                     const PressureSolverConfig& config)
    : comm_(comm.raw()), boxes_(local_boxes), ndim_(ndim), config_(config) {
  if (ndim != 2 && ndim != 3) throw core::InputError("pressure_solver.ndim", std::to_string(ndim), "2 or 3", "-");
  if (ndim == 2 && global_shape[2] != 1)
    throw core::InputError("grid.n_z", std::to_string(global_shape[2]), "1 for a 2-D run", "-");
  ensure_hypre_initialized();
  HYPRE_StructGridCreate(comm_, ndim_, &grid_);
  for (const auto& b : boxes_) {
    HYPRE_Int lo[3] = {b.lo[0], b.lo[1], b.lo[2]};
    HYPRE_Int hi[3] = {b.hi[0] - 1, b.hi[1] - 1, b.hi[2] - 1};
    HYPRE_StructGridSetExtents(grid_, lo, hi);
  }
  HYPRE_Int per[3] = {0, 0, 0};
  for (int d = 0; d < ndim_; ++d) per[d] = periodic[d] ? global_shape[d] : 0;
  // PFMG coarsens a periodic axis by 2 each level; a periodic level of one
  // cell couples the cell with itself and stalls PCG (measured: a 16-cell
  // periodic axis hit the 50-iteration cap, 12 cells did not). Stop before:
  // at most log2 of the largest power of 2 dividing the periodic sizes.
  max_levels_ = 0;
  for (int d = 0; d < ndim_; ++d)
    if (periodic[d]) {
      int lv = 1, m = global_shape[d];
      while (m % 2 == 0 && m > 2) {
        m /= 2;
        ++lv;
      }
      max_levels_ = max_levels_ == 0 ? lv : std::min(max_levels_, lv);
    }
  HYPRE_StructGridSetPeriodic(grid_, per);
  HYPRE_StructGridAssemble(grid_);

  const int nent = 2 * ndim_ + 1;
  HYPRE_StructStencilCreate(ndim_, nent, &stencil_);
  for (int e = 0; e < nent; ++e) {
    HYPRE_Int off[3] = {kOffsets[e][0], kOffsets[e][1], kOffsets[e][2]};
    HYPRE_StructStencilSetElement(stencil_, e, off);
  }
  HYPRE_StructMatrixCreate(comm_, grid_, stencil_, &A_);
  HYPRE_StructMatrixInitialize(A_);
  HYPRE_StructVectorCreate(comm_, grid_, &b_);
  HYPRE_StructVectorInitialize(b_);
  HYPRE_StructVectorCreate(comm_, grid_, &x_);
  HYPRE_StructVectorInitialize(x_);
}

HypreStructPressureSolver::~HypreStructPressureSolver() {
  destroy_solvers();
  if (x_) HYPRE_StructVectorDestroy(x_);
  if (b_) HYPRE_StructVectorDestroy(b_);
  if (A_) HYPRE_StructMatrixDestroy(A_);
  if (stencil_) HYPRE_StructStencilDestroy(stencil_);
  if (grid_) HYPRE_StructGridDestroy(grid_);
}

void HypreStructPressureSolver::destroy_solvers() {
  if (pcg_) HYPRE_StructPCGDestroy(pcg_);
  if (pfmg_) HYPRE_StructPFMGDestroy(pfmg_);
  if (pcg_smg_) HYPRE_StructPCGDestroy(pcg_smg_);
  if (smg_) HYPRE_StructSMGDestroy(smg_);
  pcg_ = pfmg_ = pcg_smg_ = smg_ = nullptr;
}

void HypreStructPressureSolver::set_operator(const SevenPointOperator& op, bool changed) {
  if (have_operator_ && !changed) return;
  const int nent = 2 * ndim_ + 1;
  HYPRE_Int entries[7] = {0, 1, 2, 3, 4, 5, 6};
  for (int bi = 0; bi < static_cast<int>(boxes_.size()); ++bi) {
    const auto& box = boxes_[bi];
    const auto dg = op.diag.view(bi);
    const auto of = op.off.view(bi);
    buf_.resize(static_cast<std::size_t>(box.volume()) * nent);
    std::size_t n = 0;
    // A running index into hypre's x-fastest box buffer: visited in order.
    grid::for_each_cell_in_order(box, [&](int i, int j, int k) {
      buf_[n++] = dg(i, j, k);
      buf_[n++] = -of(i, j, k, 0);
      buf_[n++] = -of(i + 1, j, k, 0);
      buf_[n++] = -of(i, j, k, 1);
      buf_[n++] = -of(i, j + 1, k, 1);
      if (ndim_ == 3) {
        buf_[n++] = -of(i, j, k, 2);
        buf_[n++] = -of(i, j, k + 1, 2);
      }
    });
    HYPRE_Int lo[3] = {box.lo[0], box.lo[1], box.lo[2]};
    HYPRE_Int hi[3] = {box.hi[0] - 1, box.hi[1] - 1, box.hi[2] - 1};
    HYPRE_StructMatrixSetBoxValues(A_, lo, hi, nent, entries, buf_.data());
  }
  HYPRE_StructMatrixAssemble(A_);
  have_operator_ = true;
  ++setup_age_;
  if (pcg_ == nullptr || setup_age_ >= config_.max_setup_age || config_.jacobi) need_setup_ = true;
  need_fallback_setup_ = true;
}

void HypreStructPressureSolver::copy_in(const grid::BlockField<double>& f, HYPRE_StructVector v) {
  for (int bi = 0; bi < static_cast<int>(boxes_.size()); ++bi) {
    const auto& box = boxes_[bi];
    const auto fv = f.view(bi);
    buf_.resize(static_cast<std::size_t>(box.volume()));
    std::size_t n = 0;
    grid::for_each_cell_in_order(box, [&](int i, int j, int k) { buf_[n++] = fv(i, j, k); });
    HYPRE_Int lo[3] = {box.lo[0], box.lo[1], box.lo[2]};
    HYPRE_Int hi[3] = {box.hi[0] - 1, box.hi[1] - 1, box.hi[2] - 1};
    HYPRE_StructVectorSetBoxValues(v, lo, hi, buf_.data());
  }
  HYPRE_StructVectorAssemble(v);
}

void HypreStructPressureSolver::copy_out(HYPRE_StructVector v, grid::BlockField<double>& f) {
  for (int bi = 0; bi < static_cast<int>(boxes_.size()); ++bi) {
    const auto& box = boxes_[bi];
    auto fv = f.view(bi);
    buf_.resize(static_cast<std::size_t>(box.volume()));
    HYPRE_Int lo[3] = {box.lo[0], box.lo[1], box.lo[2]};
    HYPRE_Int hi[3] = {box.hi[0] - 1, box.hi[1] - 1, box.hi[2] - 1};
    HYPRE_StructVectorGetBoxValues(v, lo, hi, buf_.data());
    std::size_t n = 0;
    grid::for_each_cell_in_order(box, [&](int i, int j, int k) { fv(i, j, k) = buf_[n++]; });
  }
}

SolveStats HypreStructPressureSolver::solve(const grid::BlockField<double>& b, grid::BlockField<double>& x) {
  if (!have_operator_) throw core::Error("HypreStructPressureSolver::solve called before set_operator");
  SolveStats st;
  copy_in(b, b_);
  copy_in(x, x_);
  if (need_setup_) {
    if (pcg_) HYPRE_StructPCGDestroy(pcg_);
    if (pfmg_) HYPRE_StructPFMGDestroy(pfmg_);
    pcg_ = make_pcg(comm_, config_, config_.max_iter);
    if (config_.jacobi) {
      HYPRE_StructPCGSetPrecond(pcg_, HYPRE_StructDiagScale, HYPRE_StructDiagScaleSetup, nullptr);
    } else {
      HYPRE_StructPFMGCreate(comm_, &pfmg_);
      HYPRE_StructPFMGSetMaxIter(pfmg_, 1);
      HYPRE_StructPFMGSetTol(pfmg_, 0.0);
      HYPRE_StructPFMGSetZeroGuess(pfmg_);
      HYPRE_StructPFMGSetRAPType(pfmg_, config_.pfmg_rap_type);
      HYPRE_StructPFMGSetRelaxType(pfmg_, config_.pfmg_relax_type);
      HYPRE_StructPFMGSetNumPreRelax(pfmg_, 1);
      HYPRE_StructPFMGSetNumPostRelax(pfmg_, 1);
      HYPRE_StructPFMGSetSkipRelax(pfmg_, config_.pfmg_skip_relax);
      HYPRE_StructPFMGSetLogging(pfmg_, 0);
      if (max_levels_ > 0) HYPRE_StructPFMGSetMaxLevels(pfmg_, max_levels_);
      HYPRE_StructPCGSetPrecond(pcg_, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, pfmg_);
    }
    HYPRE_StructPCGSetup(pcg_, A_, b_, x_);
    need_setup_ = false;
    setup_age_ = 0;
    ++setups_;
    st.setup_done = true;
  }
  HYPRE_ClearAllErrors();
  HYPRE_StructPCGSolve(pcg_, A_, b_, x_);
  HYPRE_Int it = 0;
  HYPRE_StructPCGGetNumIterations(pcg_, &it);
  HYPRE_StructPCGGetFinalRelativeResidualNorm(pcg_, &st.final_residual);
  st.iterations = static_cast<int>(it);
  // A zero final residual is a solution, even where hypre flags the breakdown of PCG on it (a 1 × 1 lateral
  // column: the first iterate already solves the system exactly).
  st.converged = ((HYPRE_GetError() == 0) && it < config_.max_iter) || st.final_residual == 0.0;
  if (!st.converged) {
    // PFMG-PCG missed the cap: restart from the current iterate with SMG,
    // whose line/plane smoothing copes with the stair-stepped masks and
    // stretched cells that stall PFMG.
    HYPRE_ClearAllErrors();
    if (need_fallback_setup_) {
      if (pcg_smg_) HYPRE_StructPCGDestroy(pcg_smg_);
      if (smg_) HYPRE_StructSMGDestroy(smg_);
      pcg_smg_ = make_pcg(comm_, config_, config_.fallback_max_iter);
      HYPRE_StructSMGCreate(comm_, &smg_);
      HYPRE_StructSMGSetMaxIter(smg_, 1);
      HYPRE_StructSMGSetTol(smg_, 0.0);
      HYPRE_StructSMGSetZeroGuess(smg_);
      HYPRE_StructSMGSetNumPreRelax(smg_, 1);
      HYPRE_StructSMGSetNumPostRelax(smg_, 1);
      HYPRE_StructPCGSetPrecond(pcg_smg_, HYPRE_StructSMGSolve, HYPRE_StructSMGSetup, smg_);
      HYPRE_StructPCGSetup(pcg_smg_, A_, b_, x_);
      need_fallback_setup_ = false;
      ++setups_;
    }
    HYPRE_StructPCGSolve(pcg_smg_, A_, b_, x_);
    HYPRE_StructPCGGetNumIterations(pcg_smg_, &it);
    HYPRE_StructPCGGetFinalRelativeResidualNorm(pcg_smg_, &st.final_residual);
    st.iterations += static_cast<int>(it);
    st.used_fallback = true;
    st.converged = ((HYPRE_GetError() == 0) && it < config_.fallback_max_iter) || st.final_residual == 0.0;
    HYPRE_ClearAllErrors();
  }
  copy_out(x_, x);
  return st;
}

}  // namespace gf::cfd
