//! The blueprint sent first in every `.rrd`: the viewer's layout of the run (see the parent
//! module's docs).

use super::{PROGRAM_GRAPH, TIMELINE_SIM_TIME};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, GraphView, Horizontal, SelectionPanel, Spatial3DView,
    StateTimelineView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

pub(super) fn blueprint() -> Blueprint {
    use rerun::blueprint::components::PanelState;
    let views = Horizontal::new([
        Vertical::new([
            Spatial3DView::new("Robot").with_origin("world").into(),
            GraphView::new("Program (active task highlighted)")
                .with_origin(PROGRAM_GRAPH)
                .into(),
        ])
        .with_row_shares([3.0, 2.0])
        .into(),
        Vertical::new([
            TimeSeriesView::new("Wrist force (N)")
                .with_origin("plots/force")
                .into(),
            TimeSeriesView::new("Predicate margins")
                .with_origin("plots/margin")
                .into(),
            StateTimelineView::new("Active task")
                .with_origin("active_task")
                .into(),
            TextLogView::new("Trace events")
                .with_origin("events")
                .into(),
        ])
        .into(),
    ])
    .with_column_shares([1.1, 1.0]);
    // The views get the window: the side panels start collapsed (one click opens
    // them), the timeline is simulated time.
    Blueprint::new(views)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(TIMELINE_SIM_TIME),
        )
}
