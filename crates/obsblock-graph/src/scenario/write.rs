//! Writing a scenario as JSON by hand: serde_json's pretty printer would put every number of every
//! edge on its own line. The output is read back by [`Scenario::from_json_str`] to the same value.

use std::fmt::Write;

use super::{ModeChoice, Scenario};
use crate::C64;

/// A float in Rust's shortest round-trip form, which is valid JSON for finite values.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn complex(z: C64) -> String {
    if z.im == 0.0 {
        num(z.re)
    } else {
        format!("[{}, {}]", num(z.re), num(z.im))
    }
}

fn ids(nodes: &[usize]) -> String {
    let inner: Vec<String> = nodes.iter().map(|v| (v + 1).to_string()).collect();
    format!("[{}]", inner.join(", "))
}

fn complex_list(values: &[C64]) -> String {
    let inner: Vec<String> = values.iter().map(|&z| complex(z)).collect();
    format!("[{}]", inner.join(", "))
}

fn string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".to_string())
}

pub(crate) fn to_json(s: &Scenario) -> String {
    let mut out = String::with_capacity(64 + 16 * s.network.edge_count());
    out.push_str("{\n");
    if let Some(name) = &s.name {
        let _ = writeln!(out, "  \"name\": {},", string(name));
    }
    if let Some(d) = &s.description {
        let _ = writeln!(out, "  \"description\": {},", string(d));
    }
    let net = &s.network;
    let _ = writeln!(
        out,
        "  \"network\": {{\n    \"nodes\": {},\n    \"directed\": {},",
        net.node_count(),
        net.is_directed()
    );
    if net.edges().is_empty() {
        out.push_str("    \"edges\": []\n");
    } else {
        out.push_str("    \"edges\": [\n");
        for (j, e) in net.edges().iter().enumerate() {
            let sep = if j + 1 < net.edge_count() { "," } else { "" };
            if e.weight == 1.0 {
                let _ = writeln!(out, "      [{}, {}]{sep}", e.from + 1, e.to + 1);
            } else {
                let _ = writeln!(
                    out,
                    "      [{}, {}, {}]{sep}",
                    e.from + 1,
                    e.to + 1,
                    num(e.weight)
                );
            }
        }
        out.push_str("    ]\n");
    }
    out.push_str("  },\n");
    let roles = &s.roles;
    let _ = write!(
        out,
        "  \"actuators\": {},\n  \"sensors\": {},\n  \"compromised\": {}",
        ids(roles.actuators()),
        ids(roles.sensors()),
        ids(roles.compromised())
    );
    if !s.design.is_empty() {
        let d = &s.design;
        let mut fields = Vec::new();
        match d.mode {
            Some(ModeChoice::Eigenvalue(l)) => fields.push(format!("\"lambda_p\": {}", complex(l))),
            Some(ModeChoice::Index(i)) => fields.push(format!("\"mode_index\": {}", i + 1)),
            None => {}
        }
        if let Some(block) = &d.block {
            fields.push(format!("\"block\": {}", complex_list(block)));
        }
        if let Some(ld) = &d.lambda_d {
            fields.push(format!("\"lambda_d\": {}", complex_list(ld)));
        }
        if let Some(p) = &d.observer_poles {
            fields.push(format!("\"observer_poles\": {}", complex_list(p)));
        }
        if let Some(local) = &d.local_sensors {
            let inner: Vec<String> = local
                .iter()
                .map(|(a, v)| format!("\"{}\": {}", a + 1, ids(v)))
                .collect();
            fields.push(format!("\"local_sensors\": {{{}}}", inner.join(", ")));
        }
        fields.push(format!("\"blocking\": \"{}\"", d.blocking.name()));
        let _ = write!(
            out,
            ",\n  \"design\": {{\n    {}\n  }}",
            fields.join(",\n    ")
        );
    }
    if let Some(sim) = &s.simulation {
        let mut fields = Vec::new();
        if let Some(t) = sim.t_end {
            fields.push(format!("\"t_end\": {}", num(t)));
        }
        if let Some(dt) = sim.dt {
            fields.push(format!("\"dt\": {}", num(dt)));
        }
        if let Some(x0) = &sim.x0 {
            let inner: Vec<String> = x0.iter().map(|&x| num(x)).collect();
            fields.push(format!("\"x0\": [{}]", inner.join(", ")));
        }
        if fields.is_empty() {
            out.push_str(",\n  \"simulation\": {}");
        } else {
            let _ = write!(
                out,
                ",\n  \"simulation\": {{\n    {}\n  }}",
                fields.join(",\n    ")
            );
        }
    }
    out.push_str("\n}\n");
    out
}
