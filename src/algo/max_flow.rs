//! Maximum flow by Dinic's algorithm, with the minimum cut's source side.
//!
//! Complexity `O(V^2 E)`. Reference: E. A. Dinic, "Algorithm for solution of a problem of
//! maximum flow in networks with power estimation", Soviet Math. Doklady 11 (1970).

/// A directed network with real capacities.
#[derive(Debug, Clone)]
pub struct FlowNetwork {
    n: usize,
    // Edge e and its reverse e ^ 1.
    to: Vec<usize>,
    cap: Vec<f64>,
    head: Vec<Vec<usize>>,
}

impl FlowNetwork {
    /// A network of `n` nodes and no arcs.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            to: Vec::new(),
            cap: Vec::new(),
            head: vec![Vec::new(); n],
        }
    }

    /// Adds an arc `u -> v` of capacity `c`.
    pub fn add_arc(&mut self, u: usize, v: usize, c: f64) {
        self.head[u].push(self.to.len());
        self.to.push(v);
        self.cap.push(c);
        self.head[v].push(self.to.len());
        self.to.push(u);
        self.cap.push(0.0);
    }

    /// The maximum `s`-`t` flow (up to `limit`: the search stops once it is reached) and,
    /// when it is below `limit`, the nodes on the source side of a minimum cut (reachable
    /// from `s` in the residual network). The network's capacities are not changed.
    pub fn max_flow(&self, s: usize, t: usize, limit: f64) -> (f64, Option<Vec<bool>>) {
        const EPS: f64 = 1e-12;
        let mut cap = self.cap.clone();
        let mut flow = 0.0;
        let mut level = vec![usize::MAX; self.n];
        let mut next = vec![0usize; self.n];
        let mut queue = std::collections::VecDeque::with_capacity(self.n);
        loop {
            // BFS levels in the residual network, up to t's: a node beyond it is on no
            // shortest augmenting path.
            level.fill(usize::MAX);
            level[s] = 0;
            queue.clear();
            queue.push_back(s);
            while let Some(u) = queue.pop_front() {
                if level[u] >= level[t] {
                    break;
                }
                for &e in &self.head[u] {
                    let v = self.to[e];
                    if cap[e] > EPS && level[v] == usize::MAX {
                        level[v] = level[u] + 1;
                        queue.push_back(v);
                    }
                }
            }
            if level[t] == usize::MAX {
                // t unreached: the search covered everything reachable from s.
                let reach = level.iter().map(|&l| l != usize::MAX).collect();
                return (flow, Some(reach));
            }
            next.fill(0);
            loop {
                let pushed = self.augment(s, t, f64::INFINITY, &mut cap, &level, &mut next);
                if pushed <= EPS {
                    break;
                }
                flow += pushed;
            }
            if flow >= limit {
                return (flow, None);
            }
        }
    }

    fn augment(
        &self,
        u: usize,
        t: usize,
        f: f64,
        cap: &mut [f64],
        level: &[usize],
        next: &mut [usize],
    ) -> f64 {
        if u == t {
            return f;
        }
        while next[u] < self.head[u].len() {
            let e = self.head[u][next[u]];
            let v = self.to[e];
            if cap[e] > 1e-12 && level[v] == level[u] + 1 {
                let pushed = self.augment(v, t, f.min(cap[e]), cap, level, next);
                if pushed > 0.0 {
                    cap[e] -= pushed;
                    cap[e ^ 1] += pushed;
                    return pushed;
                }
            }
            next[u] += 1;
        }
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_network() {
        // CLRS figure 26.1: maximum flow 23.
        let arcs = [
            (0, 1, 16.0),
            (0, 2, 13.0),
            (1, 3, 12.0),
            (2, 1, 4.0),
            (2, 4, 14.0),
            (3, 2, 9.0),
            (3, 5, 20.0),
            (4, 3, 7.0),
            (4, 5, 4.0),
        ];
        let mut g = FlowNetwork::new(6);
        for (u, v, c) in arcs {
            g.add_arc(u, v, c);
        }
        // At a limit below it, the flow stops there or above, with no cut.
        let (f, side) = g.max_flow(0, 5, 10.0);
        assert!((10.0..=23.0 + 1e-9).contains(&f) && side.is_none());
        let (f, side) = g.max_flow(0, 5, f64::INFINITY);
        let side = side.expect("below an infinite limit");
        assert!((f - 23.0).abs() < 1e-9);
        assert!(side[0] && !side[5]);
        // The cut's capacity equals the flow.
        let cut: f64 = arcs
            .iter()
            .filter(|(u, v, _)| side[*u] && !side[*v])
            .map(|x| x.2)
            .sum();
        assert!((cut - 23.0).abs() < 1e-9);
    }
}
