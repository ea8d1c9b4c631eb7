//! Hands, meshes and analyses loaded once and kept by name. A key is the
//! name (`pamh`, `builtin:vase`, a file path) with every option that
//! changes what is loaded and the size and modification time of the files
//! it reads, so an edited file is read again. Each cache keeps its
//! `capacity` most recently added entries; a load that fails is not kept.
//! Two requests for the same new entry load it once: the second waits.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

use feelgrasp::object::{Analysis, Mesh};

use super::protocol::{Failure, Kind};
use crate::cmd::hand_input::Loaded;

/// One entry: loaded once, by the first request that needs it.
type Slot<V> = Arc<OnceLock<Result<Arc<V>, Failure>>>;

/// The entries, oldest first.
type Entries<V> = VecDeque<(String, Slot<V>)>;

/// Values of type `V` by key, at most `capacity` of them.
pub struct Cache<V> {
    entries: Mutex<Entries<V>>,
    capacity: usize,
}

impl<V> Cache<V> {
    /// An empty cache keeping at most `capacity` entries (at least one).
    pub fn new(capacity: usize) -> Self {
        Cache {
            entries: Mutex::new(VecDeque::new()),
            capacity: capacity.max(1),
        }
    }

    /// The value of `key`, loaded with `load` if it is not kept yet.
    pub fn get_or_load(
        &self,
        key: String,
        load: impl FnOnce() -> Result<V, Failure>,
    ) -> Result<Arc<V>, Failure> {
        let slot = {
            let mut entries = self.lock()?;
            match entries.iter().find(|(k, _)| *k == key) {
                Some((_, slot)) => Arc::clone(slot),
                None => {
                    if entries.len() >= self.capacity {
                        entries.pop_front();
                    }
                    let slot = Slot::default();
                    entries.push_back((key, Arc::clone(&slot)));
                    slot
                }
            }
        };
        let value = slot.get_or_init(|| load().map(Arc::new)).clone();
        if value.is_err() {
            // Not kept: the next request tries again (the file may be fixed).
            self.lock()?.retain(|(_, s)| !Arc::ptr_eq(s, &slot));
        }
        value
    }

    /// How many entries are kept.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.entries.lock().map(|e| e.len()).unwrap_or(0)
    }

    fn lock(&self) -> Result<std::sync::MutexGuard<'_, Entries<V>>, Failure> {
        self.entries
            .lock()
            .map_err(|_| Failure::of(Kind::Failed, "a cache was left broken by a failure"))
    }
}

/// The service's caches.
pub struct Caches {
    /// Hands by `hand`, `side` and `params`.
    pub hands: Cache<Loaded>,
    /// Meshes by name, units and scale.
    pub meshes: Cache<Mesh>,
    /// Analyses by mesh and every analysis option.
    pub analyses: Cache<Analysis>,
}

impl Caches {
    /// Empty caches of `capacity` entries each.
    pub fn new(capacity: usize) -> Self {
        Caches {
            hands: Cache::new(capacity),
            meshes: Cache::new(capacity),
            analyses: Cache::new(capacity),
        }
    }
}

/// The size and modification time of the file at `path`, for keys: an
/// edited file gets a new key. Names that are no file (`builtin:vase`,
/// `pamh`) have none.
pub fn stamp(path: &Path) -> String {
    match std::fs::metadata(path) {
        Ok(m) => format!("{}@{:?}", m.len(), m.modified().ok()),
        Err(_) => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_loaded_once_and_a_failure_is_not_kept() {
        let cache: Cache<u32> = Cache::new(2);
        let mut loads = 0;
        for _ in 0..3 {
            let v = cache.get_or_load("a".into(), || {
                loads += 1;
                Ok(1)
            });
            assert_eq!(*v.unwrap(), 1);
        }
        assert_eq!(loads, 1);
        let bad = cache.get_or_load("b".into(), || Err(Failure::bad("mesh", "no")));
        assert!(bad.is_err());
        assert_eq!(cache.len(), 1);
    }

    #[test]
    fn the_oldest_entry_makes_room() {
        let cache: Cache<u32> = Cache::new(2);
        for (k, v) in [("a", 1), ("b", 2), ("c", 3)] {
            cache.get_or_load(k.into(), || Ok(v)).unwrap();
        }
        assert_eq!(cache.len(), 2);
        let again = cache.get_or_load("a".into(), || Ok(10)).unwrap();
        assert_eq!(*again, 10, "a was dropped and loaded again");
    }
}
