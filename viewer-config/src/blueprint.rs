//! One blueprint per scene kind (cooling, shear, gas-solid, collision): the 3-D view of the
//! particles and box beside the time series that kind is judged by, each with its theory curve,
//! the profiles below, and the run description and log in tabs. Sent with the recording (the
//! viewer opens on it) and saved as `viewer-config/blueprints/<kind>.rbl` by
//! `grains-view --write-blueprints DIR`.

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Horizontal,
    SelectionPanel, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};
use std::path::Path;

/// Scene kinds with a blueprint.
pub const KINDS: [&str; 4] = ["cooling", "shear", "gas-solid", "collision"];

fn series(name: &str, entities: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_origin("/")
        .with_contents(entities.iter().map(|e| format!("+ /{e}")))
        .into()
}

fn profile(name: &str, origin: &str) -> ContainerLike {
    BarChartView::new(name).with_origin(origin).into()
}

/// The time series panels of a scene kind: (title, entities).
pub fn panels(kind: &str) -> Vec<(&'static str, Vec<&'static str>)> {
    match kind {
        "cooling" => vec![
            (
                "T/T0 against Haff, eq. 3.6 and Müller",
                vec![
                    "analysis/cooling/theta",
                    "analysis/cooling/theta_haff",
                    "analysis/cooling/theta_present",
                    "analysis/cooling/theta_muller",
                ],
            ),
            (
                "sticking contacts <Z> against eq. 3.8",
                vec!["analysis/cooling/z_sticking", "analysis/cooling/z_present"],
            ),
            (
                "clusters",
                vec![
                    "analysis/clusters/z_mean",
                    "analysis/clusters/largest",
                    "analysis/clusters/xi_x",
                ],
            ),
        ],
        "shear" => vec![
            (
                "stress: σ*, μ",
                vec!["analysis/stress/sigma_star", "analysis/stress/mu"],
            ),
            (
                "temperature T/(γ̇D)², Ha_T",
                vec![
                    "analysis/temperature/T_scaled",
                    "analysis/temperature/T_scaled_steady_mean",
                    "analysis/temperature/Ha_T",
                ],
            ),
            (
                "energy: heating against dissipation",
                vec![
                    "analysis/stress/heating_rate",
                    "analysis/stress/dissipation_rate",
                ],
            ),
            (
                "fabric u21/u00 and Z",
                vec!["analysis/anisotropy/u21_over_u00", "analysis/anisotropy/Z"],
            ),
        ],
        "gas-solid" => vec![
            (
                "T/T0 against the mean-field ODE",
                vec![
                    "analysis/gas_solid/T_over_T0",
                    "analysis/gas_solid/T_ode_over_T0",
                ],
            ),
            (
                "fluid energy and transfer",
                vec![
                    "analysis/fluid/E_fluid",
                    "analysis/fluid/dissipation",
                    "analysis/fluid/slip_dissipation",
                ],
            ),
            (
                "mean slip and drag",
                vec!["analysis/gas_solid/Re_slip", "analysis/gas_solid/drag_F"],
            ),
        ],
        _ => vec![("kinetic temperature", vec!["frame/temperature"])],
    }
}

/// The blueprint of a scene kind (unknown kinds get the collision layout).
pub fn for_kind(kind: &str) -> Blueprint {
    let mut right: Vec<ContainerLike> = panels(kind).iter().map(|(t, e)| series(t, e)).collect();
    let mut tabs = vec![
        profile("g(r)", "/profiles/pairs/g"),
        profile("cluster sizes", "/profiles/clusters/sizes/count"),
    ];
    if kind == "gas-solid" {
        tabs.push(
            Spatial2DView::new("fluid slice")
                .with_origin("/fluid")
                .into(),
        );
    }
    right.push(Tabs::new(tabs).into());
    let left = Vertical::new([
        Spatial3DView::new("particles")
            .with_origin("/")
            .with_contents(["+ /particles", "+ /box", "+ /contacts"])
            .into(),
        Tabs::new([
            TextDocumentView::new("run").with_origin("/run").into(),
            TextDocumentView::new("legend")
                .with_origin("/legend")
                .into(),
            TextLogView::new("log").with_origin("/log").into(),
        ])
        .into(),
    ])
    .with_row_shares([3.0, 1.0]);
    // The time cursor follows the newest data (live and on opening a recording), on the
    // simulation clock; the side panels start collapsed so the views get the window.
    Blueprint::new(Horizontal::new([left.into(), Vertical::new(right).into()]))
        .with_auto_views(false)
        .with_time_panel(
            TimePanel::new()
                .with_timeline("sim_time")
                .with_play_state(PlayState::Following),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}

/// Sends the blueprint of `kind` with the recording and makes it active.
pub fn send(rec: &RecordingStream, kind: &str) -> RecordingStreamResult<()> {
    for_kind(kind).send(rec, BlueprintActivation::default())
}

/// Writes `<dir>/<kind>.rbl` for every kind: the blueprint store alone (the messages of the
/// stream that carried it are left out), so the viewer opens the file as one blueprint.
pub fn write_all(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    for kind in KINDS {
        let path = dir.join(format!("{kind}.rbl"));
        let (rec, storage) = RecordingStreamBuilder::new("grains").blueprint().memory()?;
        let carrier = rec.store_info().map(|i| i.store_id);
        send(&rec, kind)?;
        rec.flush_blocking()?;
        let sink = rerun::sink::FileSink::new(&path)?;
        for msg in storage.take() {
            if Some(msg.store_id()) != carrier.as_ref() {
                sink.send(msg);
            }
        }
        sink.flush_blocking(std::time::Duration::from_secs(10))?;
    }
    Ok(())
}
