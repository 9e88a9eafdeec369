//! A binary min-heap holding at most one key per item, with decrease-key: what label-setting
//! searches need to keep one candidate per node (a heap of `n` entries rather than of every
//! label created). Push, pop and decrease-key are `O(log n)`; memory `O(n)`.

/// A binary min-heap of items `0..n`, each with a key `(distance, preference)` ordered
/// lexicographically, ties by the smaller item (so pops are deterministic).
#[derive(Debug, Clone)]
pub struct IndexedHeap {
    heap: Vec<(f64, f64, u32)>,
    /// Position of each item in `heap`, `u32::MAX` when absent.
    position: Vec<u32>,
}

const ABSENT: u32 = u32::MAX;

fn less(a: &(f64, f64, u32), b: &(f64, f64, u32)) -> bool {
    a.0.total_cmp(&b.0)
        .then(a.1.total_cmp(&b.1))
        .then(a.2.cmp(&b.2))
        .is_lt()
}

impl IndexedHeap {
    /// An empty heap for items `0..n`.
    pub fn new(n: usize) -> Self {
        Self {
            heap: Vec::new(),
            position: vec![ABSENT; n],
        }
    }

    /// The key of `item`, if it is in the heap.
    pub fn key(&self, item: u32) -> Option<(f64, f64)> {
        let p = self.position[item as usize];
        (p != ABSENT).then(|| {
            let (d, q, _) = self.heap[p as usize];
            (d, q)
        })
    }

    /// Inserts `item` with `key`, or sets its key if present (the new key must be no larger).
    pub fn push_or_decrease(&mut self, item: u32, key: (f64, f64)) {
        let p = match self.position[item as usize] {
            ABSENT => {
                self.heap.push((key.0, key.1, item));
                self.heap.len() - 1
            }
            p => {
                debug_assert!(!less(&self.heap[p as usize], &(key.0, key.1, item)));
                self.heap[p as usize] = (key.0, key.1, item);
                p as usize
            }
        };
        self.position[item as usize] = p as u32;
        self.sift_up(p);
    }

    /// Removes and returns the item with the least key.
    pub fn pop(&mut self) -> Option<(u32, (f64, f64))> {
        let last = self.heap.pop()?;
        let top = if self.heap.is_empty() {
            last
        } else {
            let top = std::mem::replace(&mut self.heap[0], last);
            self.position[last.2 as usize] = 0;
            self.sift_down(0);
            top
        };
        self.position[top.2 as usize] = ABSENT;
        Some((top.2, (top.0, top.1)))
    }

    fn sift_up(&mut self, mut i: usize) {
        let entry = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / 2;
            if !less(&entry, &self.heap[parent]) {
                break;
            }
            self.heap[i] = self.heap[parent];
            self.position[self.heap[i].2 as usize] = i as u32;
            i = parent;
        }
        self.heap[i] = entry;
        self.position[entry.2 as usize] = i as u32;
    }

    fn sift_down(&mut self, mut i: usize) {
        let entry = self.heap[i];
        let n = self.heap.len();
        loop {
            let mut child = 2 * i + 1;
            if child >= n {
                break;
            }
            if child + 1 < n && less(&self.heap[child + 1], &self.heap[child]) {
                child += 1;
            }
            if !less(&self.heap[child], &entry) {
                break;
            }
            self.heap[i] = self.heap[child];
            self.position[self.heap[i].2 as usize] = i as u32;
            i = child;
        }
        self.heap[i] = entry;
        self.position[entry.2 as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn pops_in_key_order_after_decreases() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let n = 200;
        let mut heap = IndexedHeap::new(n);
        let mut keys = vec![None; n];
        for _ in 0..2000 {
            let item = rng.random_range(0..n as u32);
            let key = (
                rng.random_range(0..50) as f64,
                rng.random_range(0..5) as f64,
            );
            match heap.key(item) {
                Some(old) if (key.0, key.1) >= old => continue,
                _ => {}
            }
            heap.push_or_decrease(item, key);
            keys[item as usize] = Some(key);
        }
        let mut expected: Vec<(f64, f64, u32)> = keys
            .iter()
            .enumerate()
            .filter_map(|(i, k)| k.map(|(d, p)| (d, p, i as u32)))
            .collect();
        expected.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        let mut popped = Vec::new();
        while let Some((item, (d, p))) = heap.pop() {
            popped.push((d, p, item));
        }
        assert_eq!(popped, expected);
        assert!(heap.key(expected[0].2).is_none());
    }
}
