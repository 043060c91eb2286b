//! `heroic law "<brief>"`: the scale law's parameters for a mission brief.

use anyhow::Result;
use clap::Args;
use heroic_engine::camera::Intrinsics;
use heroic_engine::paper;
use heroic_engine::scale_law::{MissionBrief, ScaleLaw};

/// Arguments of `heroic law`.
#[derive(Debug, Args)]
pub struct LawArgs {
    /// The natural-language mission brief, e.g. "find the person trapped in the collapsed house".
    pub brief: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `heroic law`.
pub fn run(args: &LawArgs) -> Result<()> {
    let (brief, law) = ScaleLaw::from_text(&args.brief)?;
    if args.json {
        let out = serde_json::json!({
            "brief": brief,
            "law": law,
            "role": law.role(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print!("{}", describe(&brief, &law));
    Ok(())
}

/// The law as a table a person reads.
pub fn describe(brief: &MissionBrief, law: &ScaleLaw) -> String {
    let cam = Intrinsics::PAPER;
    let cues = if brief.visibility_cues.is_empty() {
        "none: fully visible".to_string()
    } else {
        brief.visibility_cues.join(", ")
    };
    let settings = if brief.settings.is_empty() {
        "open ground".to_string()
    } else {
        brief
            .settings
            .iter()
            .map(|s| {
                format!(
                    "{} ({}{:.1} m)",
                    s.noun,
                    if s.canopy { "canopy " } else { "overhead " },
                    s.overhead_m
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let victims = brief
        .victim_count
        .map_or("not stated".to_string(), |n| n.to_string());
    let role = if law.blind {
        "UAV blind: aerial triage, escort, route guide; the UGV searches and verifies"
    } else {
        "UAV searcher: cruise at a, sweep at s, broadcast leads; the UGV searches too"
    };
    let mut s = String::new();
    let mut line = |k: &str, v: String| s.push_str(&format!("{k:<13}{v}\n"));
    line("brief", brief.text.clone());
    line(
        "goal",
        format!(
            "{} (h = {:.2} m), written \"{}\"",
            brief.goal.noun, brief.goal.height_m, brief.goal.as_written
        ),
    );
    line(
        "visible",
        format!("nu = {:.2} (cues: {cues})", law.inputs.visible_fraction),
    );
    line("victims", victims);
    line("setting", settings);
    line(
        "R_max",
        format!(
            "{:.1} m  = f_y {:.1} px * h_vis {:.2} m / px_min {:.0} px",
            law.r_max_m,
            cam.fy_px,
            law.visible_height_m,
            paper::PX_MIN
        ),
    );
    line(
        "a*",
        format!(
            "{:.1} m  = R_max cos(phi/2), phi = {:.1} deg",
            law.balanced_altitude_m,
            cam.vertical_fov_rad().to_degrees()
        ),
    );
    line(
        "altitude a",
        format!(
            "{:.1} m  (band [{:.0}, {:.0}] m; lowest safe {:.1} m; camera decline {:.0} deg)",
            law.altitude_m,
            paper::ALTITUDE_MIN_M,
            paper::ALTITUDE_MAX_M,
            law.lowest_safe_altitude_m,
            law.camera_decline_rad.to_degrees()
        ),
    );
    line(
        "d(a)",
        format!(
            "{:.1} m  detectable ground radius at a",
            law.detectable_radius_m
        ),
    );
    line(
        "sweep s",
        format!("{:.1} m  = max(4 m, 0.75 R_max)", law.sweep_spacing_m),
    );
    line(
        "UGV radius",
        format!("{:.1} m  = min(R_max, 15 m)", law.ugv_sensing_radius_m),
    );
    line(
        "blind bit",
        format!(
            "{}  (d at lowest safe altitude = {:.1} m {} 2 m)",
            u8::from(law.blind),
            law.detectable_radius_at_lowest_m,
            if law.blind { "<" } else { ">=" }
        ),
    );
    line("role", role.to_string());
    s
}
