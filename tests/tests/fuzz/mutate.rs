//! The mutator: seeded structural changes to scenario JSON (numbers swapped for extremes, keys
//! and entries deleted or repeated, values of the wrong type) and raw text damage (truncation,
//! stray characters, a byte-order mark), plus random request options and `place` systems. Every
//! draw comes from `obsblock_graph::Rng`, so a seed names a case.

use obsblock::pipeline::{Approach, BackendChoice, Engine, ModeRequest};
use obsblock_graph::Rng;
use obsblock_linalg::C64;
use serde_json::Value;

/// Numbers hostile users type.
pub const EXTREMES: [f64; 16] = [
    0.0, 1.0, -1.0, 2.0, 3.0, 0.5, 12.0, 1e-308, 1e5, 1e15, -1e15, 1e200, 1e308, -1e308, 4e9,
    7999.0,
];

fn extreme(rng: &mut Rng) -> f64 {
    EXTREMES[rng.index(EXTREMES.len())]
}

/// JSON pointers to every value in `v`.
fn pointers(v: &Value, here: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                pointers(x, format!("{here}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                pointers(x, format!("{here}/{i}"), out);
            }
        }
        _ => {}
    }
    out.push(here);
}

fn number(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// One structural change somewhere in `v`.
fn mutate_value(rng: &mut Rng, v: &mut Value) {
    let mut all = Vec::new();
    pointers(v, String::new(), &mut all);
    let at = all[rng.index(all.len())].clone();
    let (parent, key) = at.rsplit_once('/').unwrap_or(("", ""));
    match rng.index(6) {
        0 | 1 => {
            // A number becomes an extreme (the most productive change: node ids, counts, weights).
            let numbers: Vec<&String> = all
                .iter()
                .filter(|p| v.pointer(p).is_some_and(Value::is_number))
                .collect();
            if let Some(p) = numbers.get(rng.index(numbers.len().max(1))) {
                let p = (*p).clone();
                let x = extreme(rng);
                if let Some(target) = v.pointer_mut(&p) {
                    *target = number(x);
                }
            }
        }
        2 => match v.pointer_mut(parent) {
            Some(Value::Object(map)) => {
                map.remove(key);
            }
            Some(Value::Array(items)) => {
                if let Ok(i) = key.parse::<usize>()
                    && i < items.len()
                {
                    items.remove(i);
                }
            }
            _ => {}
        },
        3 => {
            if let Some(Value::Array(items)) = v.pointer_mut(parent)
                && let Ok(i) = key.parse::<usize>()
                && i < items.len()
            {
                let copy = items[i].clone();
                items.insert(i, copy);
            }
        }
        4 => {
            let replacement = match rng.index(5) {
                0 => Value::from("x"),
                1 => Value::Array(Vec::new()),
                2 => Value::Null,
                3 => Value::from(true),
                _ => serde_json::json!([extreme(rng), extreme(rng)]),
            };
            if let Some(target) = v.pointer_mut(&at) {
                *target = replacement;
            }
        }
        _ => {
            if let Some(Value::Object(map)) = v.pointer_mut(parent) {
                let keys = ["lambda_p", "mode_index", "blocking", "t_end", "dt", "bogus"];
                map.insert(keys[rng.index(keys.len())].into(), number(extreme(rng)));
            }
        }
    }
}

/// Damage to the text itself.
fn mutate_text(rng: &mut Rng, text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let at = rng.index(chars.len().max(1));
    match rng.index(4) {
        0 => chars[..at].iter().collect(),
        1 => {
            let mut c = chars.clone();
            if at < c.len() {
                c.remove(at);
            }
            c.into_iter().collect()
        }
        2 => {
            let pool: Vec<char> = "{}[],:\"-0123456789e.\u{feff} \nx".chars().collect();
            let mut c = chars.clone();
            c.insert(at.min(c.len()), pool[rng.index(pool.len())]);
            c.into_iter().collect()
        }
        _ => format!("\u{feff}{text}"),
    }
}

/// A mutated copy of a seed scenario (JSON or edge-list text).
pub fn scenario_text(rng: &mut Rng, seed: &str) -> String {
    if let Ok(mut v) = serde_json::from_str::<Value>(seed) {
        for _ in 0..1 + rng.index(3) {
            mutate_value(rng, &mut v);
        }
        let text = serde_json::to_string(&v).unwrap_or_default();
        if rng.chance(0.15) {
            mutate_text(rng, &text)
        } else {
            text
        }
    } else {
        let mut text = seed.to_string();
        for _ in 0..1 + rng.index(3) {
            text = mutate_text(rng, &text);
        }
        text
    }
}

/// Random request options for a network of `n` nodes.
pub fn options(rng: &mut Rng, n: usize) -> obsblock::pipeline::DesignOptions {
    let approaches = [
        Approach::All,
        Approach::State,
        Approach::Output,
        Approach::Observer,
        Approach::Distributed,
    ];
    let engines = [Engine::Dense, Engine::Sparse, Engine::Auto];
    let mode = match rng.index(4) {
        0 => Some(ModeRequest::Index(rng.index(n + 3))),
        1 => Some(ModeRequest::Value(C64::new(extreme(rng), 0.0))),
        _ => None,
    };
    // Several modes at once: indices in and out of range, repeats, extreme values.
    let block = rng.chance(0.15).then(|| {
        (0..rng.index(5))
            .map(|_| match rng.index(3) {
                0 => ModeRequest::Value(C64::new(extreme(rng), 0.0)),
                _ => ModeRequest::Index(rng.index(n + 3)),
            })
            .collect()
    });
    obsblock::pipeline::DesignOptions {
        approach: approaches[rng.index(approaches.len())],
        block,
        engine: engines[rng.index(engines.len())],
        backend: if rng.chance(0.5) {
            BackendChoice::Faer
        } else {
            BackendChoice::Nalgebra
        },
        mode,
        sensors: rng
            .chance(0.2)
            .then(|| (0..rng.index(4)).map(|_| rng.index(n + 2)).collect()),
        ..Default::default()
    }
}

/// A random `place` system: small, with extreme entries and awkward poles.
pub fn system(
    rng: &mut Rng,
) -> (
    nalgebra::DMatrix<f64>,
    nalgebra::DMatrix<f64>,
    Vec<C64>,
    bool,
) {
    let n = 1 + rng.index(6);
    let q = 1 + rng.index(3);
    let entry = |rng: &mut Rng| {
        if rng.chance(0.1) {
            extreme(rng)
        } else {
            rng.uniform(-2.0, 2.0)
        }
    };
    let a = nalgebra::DMatrix::from_fn(n, n, |_, _| entry(rng));
    let b = nalgebra::DMatrix::from_fn(n, q, |_, _| entry(rng));
    let partial = rng.chance(0.3);
    let count = if partial {
        1 + rng.index(n)
    } else {
        n + usize::from(rng.chance(0.1))
    };
    let mut poles = Vec::new();
    while poles.len() < count {
        match rng.index(4) {
            0 if poles.len() + 2 <= count => {
                let z = C64::new(-rng.uniform(0.1, 5.0), rng.uniform(0.1, 3.0));
                poles.push(z);
                poles.push(z.conj());
            }
            1 => poles.push(C64::new(-extreme(rng).abs() - 0.5, 0.0)),
            2 if rng.chance(0.1) => poles.push(C64::new(-1.0, 1.0)),
            _ => poles.push(C64::new(-rng.uniform(0.1, 5.0), 0.0)),
        }
    }
    (a, b, poles, partial)
}
