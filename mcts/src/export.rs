//! Export of the top levels of a tree, for debugging and pictures: Graphviz DOT and JSON.

use std::fmt::Write;

use serde_json::{Value, json};

use crate::tree::{NO_SLOT, NodeId, Proof, Tree};

/// The nodes of `tree` down to depth `max_depth` (the root is depth 0) as a Graphviz DOT
/// digraph. Each node shows its id, visits, mean and best return; each edge the action as
/// rendered by `label`. Dead ends are grey, goals green.
pub fn to_dot<S, A>(
    tree: &Tree<S, A>,
    max_depth: usize,
    mut label: impl FnMut(&A) -> String,
) -> String {
    let mut out = String::from("digraph mcts {\n  node [shape=box, fontname=\"monospace\"];\n");
    let mut stack = vec![tree.root()];
    while let Some(id) = stack.pop() {
        let n = tree.node(id);
        let style = if n.is_goal() {
            ", style=filled, fillcolor=palegreen"
        } else if n.is_dead_end() {
            ", style=filled, fillcolor=grey80"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  n{} [label=\"#{} n={}\\nmean={:.4}\\nbest={:.4}\"{}];",
            id.0,
            id.0,
            n.visits(),
            n.mean(),
            n.best(),
            style
        );
        if n.depth() < max_depth {
            for &c in tree.children(id).iter().rev() {
                let a = tree.action(c).map(&mut label).unwrap_or_default();
                let _ = writeln!(
                    out,
                    "  n{} -> n{} [label=\"{}\"];",
                    id.0,
                    c.0,
                    a.replace('"', "\\\"")
                );
                stack.push(c);
            }
        }
    }
    out.push_str("}\n");
    out
}

/// The nodes of `tree` down to depth `max_depth` as nested JSON objects
/// `{id, action, prior, key, visits, mean, best, sum, sum_sq, goal, terminal, dead_end,
/// exhausted, repetition, proven, shared, children: [...]}` (`best` is `null` for unvisited
/// nodes; `action` and `prior` are `null` at the root, `prior` also when no priors are kept;
/// `key` is the transposition key or `null`; `proven` is `"win"`, `"loss"` or `"draw"` for
/// the player to move at the node, or `null`; `shared` is the `{visits, mean}` of the
/// transposition entry selection reads (returns from the root), or `null`). Each node is
/// listed once, under its parent.
pub fn to_json<S, A>(
    tree: &Tree<S, A>,
    max_depth: usize,
    mut label: impl FnMut(&A) -> String,
) -> Value {
    fn rec<S, A>(
        tree: &Tree<S, A>,
        id: NodeId,
        max_depth: usize,
        label: &mut dyn FnMut(&A) -> String,
    ) -> Value {
        let n = tree.node(id);
        let children: Vec<Value> = if n.depth() < max_depth {
            tree.children(id)
                .iter()
                .map(|&c| rec(tree, c, max_depth, label))
                .collect()
        } else {
            Vec::new()
        };
        let proven = n.proof().map(|p| match p {
            Proof::Win => "win",
            Proof::Loss => "loss",
            Proof::Draw => "draw",
        });
        let shared = tree
            .slots
            .get(id.index())
            .filter(|&&s| s != NO_SLOT)
            .map(|_| {
                let st = tree.selection_stats(id);
                json!({"visits": st.visits, "mean": st.mean()})
            });
        json!({
            "id": id.0,
            "action": tree.action(id).map(&mut *label),
            "prior": tree.prior(id),
            "key": tree.key(id),
            "visits": n.visits(),
            "mean": n.mean(),
            "best": if n.best().is_finite() { Some(n.best()) } else { None },
            "sum": n.reward_sum(),
            "sum_sq": n.reward_sq_sum(),
            "goal": n.is_goal(),
            "terminal": n.is_terminal(),
            "dead_end": n.is_dead_end(),
            "exhausted": n.is_exhausted(),
            "repetition": n.is_repetition(),
            "proven": proven,
            "shared": shared,
            "children": children,
        })
    }
    rec(tree, tree.root(), max_depth, &mut label)
}

impl<S, A> Tree<S, A> {
    /// See [`to_dot`].
    pub fn to_dot(&self, max_depth: usize, label: impl FnMut(&A) -> String) -> String {
        to_dot(self, max_depth, label)
    }

    /// See [`to_json`].
    pub fn to_json(&self, max_depth: usize, label: impl FnMut(&A) -> String) -> Value {
        to_json(self, max_depth, label)
    }
}
