//! The channel-fault flags shared by `run`, `gui` and `eval` (the soak has its own grid): `--drop P`,
//! `--delay S`, `--jitter S`, `--duplicate P`, `--reorder [P]`, `--outage ROBOT:T0-T1`.
//! Probabilities are fractions (`0.3`) or percentages (`30%`).

use anyhow::Result;
use clap::Args;
use heroic_engine::protocol::{ChannelConfig, Outage, Sender};

/// Channel faults as flags; each one given overrides the configuration it is applied to.
#[derive(Clone, Debug, Default, Args)]
pub struct FaultArgs {
    /// Probability a delivery is lost: 0.3 or 30%.
    #[arg(long, allow_hyphen_values = true, value_name = "P", value_parser = parse_probability)]
    pub drop: Option<f32>,
    /// Mean message latency, seconds (default 0.3).
    #[arg(long, allow_hyphen_values = true, value_name = "S", value_parser = parse_seconds)]
    pub delay: Option<f32>,
    /// Uniform jitter added to the latency, seconds (default 0.2).
    #[arg(long, allow_hyphen_values = true, value_name = "S", value_parser = parse_seconds)]
    pub jitter: Option<f32>,
    /// Probability a delivery arrives twice: 0.1 or 10%.
    #[arg(long, allow_hyphen_values = true, value_name = "P", value_parser = parse_probability)]
    pub duplicate: Option<f32>,
    /// Hold deliveries back (up to 3 s more) so later ones overtake them; with no value
    /// 30% of deliveries are held.
    #[arg(long, value_name = "P", value_parser = parse_probability, num_args = 0..=1,
          default_missing_value = "0.3")]
    pub reorder: Option<f32>,
    /// A window in which one robot hears nothing: "ugv:120-180" (sim seconds; may repeat).
    #[arg(long = "outage", allow_hyphen_values = true, value_name = "ROBOT:T0-T1", value_parser = parse_outage)]
    pub outages: Vec<Outage>,
}

impl FaultArgs {
    /// `channel` with every fault given here in force; an error names a bad combination.
    pub fn apply(&self, channel: &mut ChannelConfig) -> Result<()> {
        let set = |slot: &mut f32, v: Option<f32>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut channel.drop_prob, self.drop);
        set(&mut channel.latency_s, self.delay);
        set(&mut channel.jitter_s, self.jitter);
        set(&mut channel.duplicate_prob, self.duplicate);
        set(&mut channel.reorder_prob, self.reorder);
        channel.outages.extend(self.outages.iter().copied());
        channel
            .validate()
            .map_err(|e| anyhow::anyhow!("channel faults: {e}"))
    }
}

/// A probability: a fraction in [0, 1] or a percentage ("30%").
pub fn parse_probability(s: &str) -> Result<f32, String> {
    let t = s.trim();
    let (number, per) = match t.strip_suffix('%') {
        Some(n) => (n.trim(), 100.0),
        None => (t, 1.0),
    };
    match number.parse::<f32>().map(|x| x / per) {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!(
            "expected a probability from 0 to 1 or a percentage (0.3 or 30%), got '{s}'"
        )),
    }
}

/// A non-negative number of seconds, at most 600.
pub fn parse_seconds(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(x) if x.is_finite() && (0.0..=600.0).contains(&x) => Ok(x),
        _ => Err(format!("expected seconds from 0 to 600, got '{s}'")),
    }
}

/// An outage "ROBOT:T0-T1": `uav` or `ugv`, and a window of sim seconds.
pub fn parse_outage(s: &str) -> Result<Outage, String> {
    let bad = || {
        format!("expected ROBOT:T0-T1 with ROBOT uav or ugv, for example ugv:120-180, got '{s}'")
    };
    let (robot, window) = s.split_once(':').ok_or_else(bad)?;
    let robot = match robot.trim().to_ascii_lowercase().as_str() {
        "uav" => Sender::Uav,
        "ugv" => Sender::Ugv,
        _ => return Err(bad()),
    };
    let (from, to) = window.split_once('-').ok_or_else(bad)?;
    let (Ok(from_s), Ok(to_s)) = (from.trim().parse::<f32>(), to.trim().parse::<f32>()) else {
        return Err(bad());
    };
    if !(from_s.is_finite() && to_s.is_finite() && from_s >= 0.0 && to_s > from_s) {
        return Err(format!(
            "outage '{s}': the window must run forward from a time >= 0"
        ));
    }
    Ok(Outage {
        robot,
        from_s,
        to_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_read_as_fractions_or_percentages() {
        assert_eq!(parse_probability("0.3"), Ok(0.3));
        assert_eq!(parse_probability("30%"), Ok(0.3));
        for bad in ["1.5", "-0.1", "150%", "lots", ""] {
            assert!(parse_probability(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn an_outage_names_a_robot_and_a_forward_window() {
        let o = parse_outage("ugv:120-180").unwrap();
        assert_eq!((o.robot, o.from_s, o.to_s), (Sender::Ugv, 120.0, 180.0));
        for bad in [
            "operator:1-2",
            "ugv:180-120",
            "ugv:1",
            "ugv",
            "uav:a-b",
            "uav:-5-3",
        ] {
            assert!(parse_outage(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn flags_override_only_what_they_name() {
        let args = FaultArgs {
            drop: Some(0.5),
            reorder: Some(0.3),
            ..FaultArgs::default()
        };
        let mut c = ChannelConfig::default();
        args.apply(&mut c).unwrap();
        assert_eq!((c.drop_prob, c.reorder_prob), (0.5, 0.3));
        assert_eq!(c.latency_s, ChannelConfig::default().latency_s);
    }
}
