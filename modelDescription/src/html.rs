//! The FMU's documentation page (documentation/index.html), from the variable table.

use gpsins::fmi2::{Causality, VarType, GUID, MODEL_NAME, VARIABLES};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The documentation page.
pub fn html() -> String {
    let mut rows = String::new();
    for (group, causality) in
        [("Parameters", Causality::Parameter), ("Inputs", Causality::Input), ("Outputs", Causality::Output)]
    {
        rows.push_str(&format!("<h2>{group}</h2>\n<table>\n<tr><th>name</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>meaning</th><th>group</th></tr>\n"));
        for v in VARIABLES.iter().filter(|v| v.causality == causality) {
            let ty = match v.ty {
                VarType::Real => "Real",
                VarType::Integer => "Integer",
                VarType::Boolean => "Boolean",
            };
            let range = match (v.min, v.max) {
                (Some(a), Some(b)) => format!("[{a}, {b}]"),
                _ => String::new(),
            };
            rows.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{ty}</td><td>{}</td><td>{}</td><td>{range}</td><td>{}</td><td>{}</td></tr>\n",
                escape(v.name),
                escape(v.unit.unwrap_or("")),
                v.start.map(|s| s.to_string()).unwrap_or_default(),
                escape(v.description),
                v.group.name()
            ));
        }
        rows.push_str("</table>\n");
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{MODEL_NAME} FMU</title>\n\
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}}td,th{{border-bottom:1px solid #ccc;padding:2px 6px;text-align:left}}</style>\n\
</head><body>\n<h1>{MODEL_NAME}: GPS/INS navigation filter (FMI 2.0 co-simulation)</h1>\n\
<p>GUID <code>{GUID}</code>. Body frame FRD at the IMU, local frame NED, WGS84. Angles of pose in degrees, \
everything else SI. At communication point t the master sets the IMU samples describing [t, t+h] and any GNSS \
measurement valid at t; fmi2DoStep(t, h) fuses the measurement, then propagates to t+h.</p>\n{rows}</body></html>\n"
    )
}
