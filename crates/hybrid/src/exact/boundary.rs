//! The guards' values at a chunk's end, read as the loop reads them.
//!
//! The engine chooses its own boundaries (chunk ends every longest chunk of `chunk.rs`, cached
//! lengths, landings on time events), and a root may fall exactly on one. Two readings of a
//! guard exist there: the chunk's polynomial at its end, and the model's guard
//! ([`crate::HybridModel::guard`], the sliding exits' rates) on the propagated state `z(t1)`,
//! which is what the loop carries into the next chunk (`g_now`) and what it reads again after
//! a time event. They differ by rounding, and a root on the boundary used to fall between
//! them: the polynomial a rounding before the surface (no crossing in the chunk), the
//! propagated state exactly on it (a chunk starting at zero does not fire), so the crossing
//! was never reported. The chunk's scan therefore decides its last piece on the loop's
//! reading, and the loop carries that same value on into the next scan's first piece
//! (`isolate::scan`; a piece the polynomial excludes whose end readings cross has its
//! crossing on the boundary that disagrees): a root on a boundary is reported once, with the
//! direction rules of the DP5 path (whose step end is both the end of one scan and the start
//! of the next).

use crate::affine::AffineModel;
use crate::error::SimError;
use crate::observer::Observer;
use crate::simulator::Core;

use super::Exact;

impl Exact {
    /// The active slots' values at the current chunk's end `t1` into `g_end` (units of each
    /// guard): the loop's own reading ([`Core::eval_all`]) at the propagated state `z(t1)`.
    /// No guard reads the quadratures, so those of the open piece's start stand in for them.
    pub(super) fn end_values<M: AffineModel, O: Observer<M>>(
        &mut self,
        core: &mut Core<'_, M, O>,
    ) -> Result<(), SimError> {
        if self.g_end_ready {
            return Ok(());
        }
        self.ensure_z1(core)?;
        let q = self.q;
        self.xg[..q].copy_from_slice(&self.z1[..q]);
        self.xg[q..].copy_from_slice(&self.q_piece);
        self.g_end.resize(core.active.len(), 0.0);
        core.eval_all(self.t1, &self.xg, &mut self.g_end);
        self.g_end_ready = true;
        Ok(())
    }
}
