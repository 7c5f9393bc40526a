//! A plain layout of an [`Rtn`] for viewers that draw nodes at given positions (the
//! recording's graph view): one row per network, the main one first, each read left to
//! right from its entry; nodes at the same distance from the entry are stacked in the order
//! the RTN made them (a servo's failure node above what follows its goal). Deterministic: a
//! function of the program alone.

use std::collections::VecDeque;

use super::{EdgeKind, NetworkIx, NodeIx, NodeKind, Rtn};

/// Horizontal distance between the steps of a network, in the layout's units.
pub const STEP_X: f32 = 120.0;
/// Vertical distance between nodes at the same step, and between networks.
pub const STEP_Y: f32 = 70.0;

/// Each node's position `[x, y]`, indexed as [`Rtn::nodes`].
pub fn positions(rtn: &Rtn) -> Vec<[f32; 2]> {
    let mut position = vec![[0.0f32; 2]; rtn.nodes.len()];
    let mut top = 0.0f32;
    for (n, network) in rtn.networks.iter().enumerate() {
        // Steps from the entry, along the network's own edges (breadth first, so a
        // loop back cannot push a node further).
        let mut step: Vec<Option<usize>> = vec![None; rtn.nodes.len()];
        step[network.entry.0] = Some(0);
        let mut queue = VecDeque::from([network.entry]);
        while let Some(ix) = queue.pop_front() {
            let next = step[ix.0].unwrap_or(0) + 1;
            for e in rtn.out_edges(ix) {
                if e.kind == EdgeKind::Flow
                    && rtn.node(e.to).network.0 == n
                    && step[e.to.0].is_none()
                {
                    step[e.to.0] = Some(next);
                    queue.push_back(e.to);
                }
            }
        }
        let mut stacked: Vec<usize> = Vec::new();
        let mut deepest = 0;
        for (NodeIx(i), _) in rtn.nodes_of(NetworkIx(n)) {
            let s = step[i].unwrap_or(0);
            if stacked.len() <= s {
                stacked.resize(s + 1, 0);
            }
            position[i] = [s as f32 * STEP_X, top + stacked[s] as f32 * STEP_Y];
            stacked[s] += 1;
            deepest = deepest.max(stacked[s]);
        }
        top += (deepest as f32 + 0.5) * STEP_Y;
    }
    position
}

/// What a node is called in a picture: a network's entry by the network's title, an
/// unnamed exit `return`, a failure node by the event that leads there (`¬I_P`, `¬G_T`),
/// anything else by its label.
pub fn caption(rtn: &Rtn, node: NodeIx) -> String {
    let n = rtn.node(node);
    match n.kind {
        NodeKind::Entry => rtn.network(n.network).title(),
        NodeKind::Exit if n.label.is_empty() => "return".to_string(),
        NodeKind::Failure { .. } => rtn
            .edges
            .iter()
            .find(|e| e.to == node && !e.label.is_empty())
            .map_or_else(|| n.label.clone(), |e| e.label.clone()),
        _ => n.label.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn networks_are_rows_and_a_servo_failure_stacks_above_what_follows_its_goal() {
        let (program, analysis) = crate::analyse_source(
            "task P; task Q; task R;
             grammar T { start t1  t1 -> C_P t2  t2 -> C_Q t3  t3 -> C_R }",
        )
        .expect("program compiles");
        let rtn = Rtn::new(&program, &analysis);
        let at = positions(&rtn);
        assert_eq!(at.len(), rtn.nodes.len());
        let find = |id: &str| rtn.find(id).unwrap_or_else(|| panic!("no node `{id}`"));
        // The main network is the first row, its entry at the origin; t2 is a row below.
        let t1 = rtn.networks[0].entry;
        let t2 = rtn.networks[1].entry;
        assert_eq!(at[t1.0], [0.0, 0.0]);
        assert_eq!(at[t2.0][0], 0.0);
        assert!(at[t2.0][1] > at[t1.0][1]);
        // C_P one step after the entry; its failure one further, with the call of t2 that
        // follows its goal stacked below it.
        let p = find("T/t1/a0/e0");
        assert_eq!(at[p.0], [STEP_X, 0.0]);
        let failure = rtn
            .out_edges(p)
            .find(|e| e.label == "¬I_P")
            .expect("C_P fails by ¬I_P")
            .to;
        let call = find("T/t1/a0/e1");
        assert_eq!(at[call.0][0], 2.0 * STEP_X);
        assert_eq!(at[failure.0][0], 2.0 * STEP_X);
        assert_eq!(at[failure.0][1], 0.0);
        assert_eq!(at[call.0][1], STEP_Y);
        // Captions: the failure by its event, the entry by its network's title.
        assert_eq!(caption(&rtn, failure), "¬I_P");
        assert_eq!(caption(&rtn, t1), rtn.networks[0].title());
    }
}
