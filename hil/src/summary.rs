//! The one-line JSON summaries printed on stdout at the end of a run.

use crate::replay::ReplaySummary;
use crate::timing::LatencySummary;
use crate::udp::UdpSummary;
use serde_json::{json, Value};

/// `v` rounded to `decimals` (null when not finite): the figures are measurements, their last
/// digits noise.
fn num(v: f64, decimals: i32) -> Value {
    let scale = 10f64.powi(decimals);
    if v.is_finite() {
        json!((v * scale).round() / scale)
    } else {
        Value::Null
    }
}

fn latency(l: &LatencySummary) -> Value {
    json!({"p50": num(l.p50_us, 3), "p99": num(l.p99_us, 3), "max": num(l.max_us, 3)})
}

/// The replay summary line; `fifo` is the SCHED_FIFO priority the loop ran at, if any.
pub fn replay_json(s: &ReplaySummary, realtime: bool, fifo: Option<i32>) -> String {
    json!({
        "command": "replay",
        "realtime": realtime,
        "sched_fifo_priority": fifo,
        "steps": s.steps,
        "wall_s": num(s.wall_s, 6),
        "steps_per_s": num(s.steps_per_s(), 1),
        "latency_us": latency(&s.latency),
        "deadline_misses": s.deadline_misses,
        "release_late_max_us": num(s.release_late_max_us.unwrap_or(f64::NAN), 3),
        "warnings": s.warnings,
    })
    .to_string()
}

/// The UDP bridge summary line; `fifo` as for [`replay_json`].
pub fn udp_json(s: &UdpSummary, fifo: Option<i32>) -> String {
    let r = &s.refused;
    json!({
        "command": "udp",
        "listen": s.listen.map(|a| a.to_string()).unwrap_or_default(),
        "sched_fifo_priority": fifo,
        "packets": s.packets,
        "accepted": s.accepted,
        "refused_total": r.total(),
        "refused": {
            "size": r.size,
            "magic": r.magic,
            "version": r.version,
            "duplicate": r.duplicate,
            "out_of_order": r.out_of_order,
            "time": r.time,
        },
        "lost": s.lost,
        "filled_steps": s.filled_steps,
        "send_errors": s.send_errors,
        "warnings": s.warnings,
        "wall_s": num(s.wall_s, 6),
        "latency_us": latency(&s.latency),
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replay_line_is_json_with_nulls_for_unmeasured_values() {
        let s = ReplaySummary {
            steps: 4,
            wall_s: 0.5,
            latency: LatencySummary { count: 4, p50_us: 1.25, p99_us: 2.0, max_us: 3.0 },
            deadline_misses: None,
            release_late_max_us: None,
            warnings: 1,
        };
        assert_eq!(
            replay_json(&s, false, None),
            "{\"command\":\"replay\",\"realtime\":false,\"sched_fifo_priority\":null,\"steps\":4,\"wall_s\":0.5,\
             \"steps_per_s\":8.0,\"latency_us\":{\"p50\":1.25,\"p99\":2.0,\"max\":3.0},\
             \"deadline_misses\":null,\"release_late_max_us\":null,\"warnings\":1}"
        );
        let rt = ReplaySummary { deadline_misses: Some(0), release_late_max_us: Some(4.5), ..s };
        assert!(replay_json(&rt, true, Some(80)).contains("\"sched_fifo_priority\":80,"));
        assert!(replay_json(&rt, true, None).contains("\"deadline_misses\":0,\"release_late_max_us\":4.5"));
    }

    #[test]
    fn udp_line_counts_every_reason() {
        let mut s = UdpSummary::default();
        s.refused.duplicate = 2;
        s.refused.size = 1;
        let line = udp_json(&s, None);
        assert!(line.contains("\"refused_total\":3,\"refused\":{\"size\":1,\"magic\":0"), "{line}");
        assert!(
            line.starts_with("{\"command\":\"udp\",\"listen\":\"\",\"sched_fifo_priority\":null,")
                && line.ends_with('}')
        );
    }
}
