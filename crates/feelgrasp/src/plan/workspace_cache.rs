//! The hand's workspace, computed once per process for each hand and
//! resolution: it depends on the hand alone, not on the object, so a
//! batch of objects, a service or a notebook planning many objects with
//! one hand sweeps its joint space once (about a tenth of an exhaustive
//! plan's work on the PAMH).

use std::sync::{Arc, Mutex};

use crate::hand::model::HandModel;
use crate::hand::workspace::Workspace;
use crate::hand::Result;

/// Hands kept; the oldest is dropped first.
const KEPT: usize = 4;

type Entry = (HandModel, u64, Arc<Workspace>);

static CACHE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

/// [`Workspace::compute`] of `hand` at `res` (m), shared with every earlier
/// call for an equal hand and the same resolution.
pub fn workspace_for(hand: &HandModel, res: f64) -> Result<Arc<Workspace>> {
    let key = res.to_bits();
    let found = |cache: &[Entry]| {
        cache
            .iter()
            .find(|(h, r, _)| *r == key && h == hand)
            .map(|(_, _, w)| w.clone())
    };
    if let Some(w) = found(&CACHE.lock().unwrap_or_else(|e| e.into_inner())) {
        return Ok(w);
    }
    // Computed outside the lock: other plans go on meanwhile (two threads
    // may both compute it once; the answers are the same).
    let w = Arc::new(Workspace::compute(hand, res)?);
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(w) = found(&cache) {
        return Ok(w);
    }
    if cache.len() >= KEPT {
        cache.remove(0);
    }
    cache.push((hand.clone(), key, w.clone()));
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::Pamh;

    #[test]
    fn an_equal_hand_shares_the_workspace_and_it_is_the_computed_one() {
        let hand = Pamh::builtin().model;
        let a = workspace_for(&hand, 0.006).unwrap();
        let b = workspace_for(&hand.clone(), 0.006).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(*a, Workspace::compute(&hand, 0.006).unwrap());
        // Another resolution, or another hand, is another workspace.
        let c = workspace_for(&hand, 0.008).unwrap();
        assert!(!Arc::ptr_eq(&a, &c));
        let mut other = hand.clone();
        let k = other.free[1];
        other.joints[k].upper -= 0.3;
        let d = workspace_for(&other, 0.006).unwrap();
        assert!(!Arc::ptr_eq(&a, &d));
        assert_ne!(*a, *d);
    }
}
