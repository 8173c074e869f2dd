//! The JSON Schema of the solution format (`contact/schema/solution.schema.json`) agrees with
//! what `Solution` writes and reads.
//!
//! The schema is checked by a small validator below that implements the draft 2020-12
//! keywords the schema uses (and the test fails if the schema uses any other).

use crate::common::{block_slide_solution, load, transverse_rotate_solution};
use mico_contact::solution::{Solution, Status};
use serde_json::Value;

fn schema() -> Value {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schema/solution.schema.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const KEYWORDS: [&str; 17] = [
    "$schema",
    "$id",
    "$defs",
    "$ref",
    "title",
    "description",
    "type",
    "enum",
    "required",
    "properties",
    "additionalProperties",
    "items",
    "minItems",
    "maxItems",
    "minimum",
    "anyOf",
    "default",
];

/// Every keyword in every (sub)schema is one the validator implements.
fn keywords_supported(s: &Value, path: &str) {
    let Some(obj) = s.as_object() else { return };
    for (k, v) in obj {
        assert!(KEYWORDS.contains(&k.as_str()), "unsupported keyword `{k}` at {path}");
        match k.as_str() {
            "properties" | "$defs" => {
                for (name, sub) in v.as_object().unwrap() {
                    keywords_supported(sub, &format!("{path}/{k}/{name}"));
                }
            }
            "items" | "additionalProperties" => keywords_supported(v, &format!("{path}/{k}")),
            "anyOf" => {
                for (i, sub) in v.as_array().unwrap().iter().enumerate() {
                    keywords_supported(sub, &format!("{path}/{k}/{i}"));
                }
            }
            _ => {}
        }
    }
}

fn type_ok(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "number" => v.is_number(),
        "integer" => v.is_i64() || v.is_u64() || v.as_f64().is_some_and(|x| x.fract() == 0.0),
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        _ => panic!("unknown type {t}"),
    }
}

/// Validates `v` against schema `s` (root `root` for `$ref`), collecting error paths.
fn validate(root: &Value, s: &Value, v: &Value, path: &str, errors: &mut Vec<String>) {
    let Some(obj) = s.as_object() else { return };
    if let Some(r) = obj.get("$ref").and_then(Value::as_str) {
        let name = r.strip_prefix("#/$defs/").expect("only local $defs refs");
        validate(root, &root["$defs"][name], v, path, errors);
    }
    if let Some(t) = obj.get("type") {
        let ok = match t {
            Value::String(t) => type_ok(t, v),
            Value::Array(ts) => ts.iter().any(|t| type_ok(t.as_str().unwrap(), v)),
            _ => panic!("bad type"),
        };
        if !ok {
            errors.push(format!("{path}: expected type {t}, got {v}"));
            return;
        }
    }
    if let Some(e) = obj.get("enum").and_then(Value::as_array) {
        if !e.contains(v) {
            errors.push(format!("{path}: {v} not in {e:?}"));
        }
    }
    if let (Some(m), Some(x)) = (obj.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < m {
            errors.push(format!("{path}: {x} < minimum {m}"));
        }
    }
    if let Some(any) = obj.get("anyOf").and_then(Value::as_array) {
        let ok = any.iter().any(|sub| {
            let mut e = Vec::new();
            validate(root, sub, v, path, &mut e);
            e.is_empty()
        });
        if !ok {
            errors.push(format!("{path}: {v} matches none of anyOf"));
        }
    }
    if let Some(o) = v.as_object() {
        if let Some(req) = obj.get("required").and_then(Value::as_array) {
            for r in req {
                if !o.contains_key(r.as_str().unwrap()) {
                    errors.push(format!("{path}: missing required `{}`", r.as_str().unwrap()));
                }
            }
        }
        let props = obj.get("properties").and_then(Value::as_object);
        for (k, val) in o {
            match props.and_then(|p| p.get(k)) {
                Some(sub) => validate(root, sub, val, &format!("{path}.{k}"), errors),
                None => {
                    if obj.get("additionalProperties") == Some(&Value::Bool(false)) {
                        errors.push(format!("{path}: unexpected property `{k}`"));
                    }
                }
            }
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(n) = obj.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < n {
                errors.push(format!("{path}: fewer than {n} items"));
            }
        }
        if let Some(n) = obj.get("maxItems").and_then(Value::as_u64) {
            if (a.len() as u64) > n {
                errors.push(format!("{path}: more than {n} items"));
            }
        }
        if let Some(items) = obj.get("items") {
            for (i, x) in a.iter().enumerate() {
                validate(root, items, x, &format!("{path}[{i}]"), errors);
            }
        }
    }
}

fn errors_of(v: &Value) -> Vec<String> {
    let s = schema();
    let mut e = Vec::new();
    validate(&s, &s, v, "$", &mut e);
    e
}

fn json_of(sol: &Solution) -> Value {
    serde_json::from_str(&sol.to_json_pretty().unwrap()).unwrap()
}

#[test]
fn schema_uses_only_supported_keywords() {
    let s = schema();
    assert_eq!(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
    keywords_supported(&s, "#");
}

#[test]
fn serialised_solutions_validate() {
    let slide = load("block_slide_1f");
    let rot = load("transverse_rotate_2f");
    let mut with_reserved = block_slide_solution(&slide, 0.0);
    with_reserved.verdict = Some("verified".into());
    with_reserved.worst_torque_residual = Some(1e-9);
    with_reserved.refinement_rounds = Some(2);
    with_reserved.exact_bound = Some(0.5);
    let mut limit = Solution::without_plan(Status::TimeLimit, "bnb");
    limit.bound = Some(f64::NEG_INFINITY);
    limit.nodes = Some(1200);
    limit.solve_seconds = 2.5;
    for sol in [
        block_slide_solution(&slide, 0.0),
        transverse_rotate_solution(&rot),
        with_reserved,
        Solution::without_plan(Status::Infeasible, "highs"),
        limit,
    ] {
        let v = json_of(&sol);
        let e = errors_of(&v);
        assert!(e.is_empty(), "{e:#?}\n{v}");
    }
}

#[test]
fn fixture_plans_validate() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/plans");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let e = errors_of(&v);
            assert!(e.is_empty(), "{}: {e:#?}", path.display());
            n += 1;
        }
    }
    assert!(n > 0);
}

#[test]
fn every_status_spelling_is_in_the_schema() {
    for st in [
        Status::Optimal,
        Status::Infeasible,
        Status::TimeLimit,
        Status::NodeLimit,
        Status::Unbounded,
        Status::NumericalError,
    ] {
        let v = json_of(&Solution::without_plan(st, "x"));
        assert_eq!(v["status"], st.as_str());
        assert!(errors_of(&v).is_empty(), "{st}");
    }
}

#[test]
fn schema_and_serde_reject_the_same_mistakes() {
    let slide = load("block_slide_1f");
    let good = json_of(&block_slide_solution(&slide, 0.0));
    type Edit = fn(&mut Value);
    let edits: Vec<(&str, Edit)> = vec![
        ("status spelled wrong", |v| v["status"] = "Optimal".into()),
        ("missing objective", |v| {
            v.as_object_mut().unwrap().remove("objective");
        }),
        ("missing steps", |v| {
            v.as_object_mut().unwrap().remove("steps");
        }),
        ("extra top-level field", |v| v["colour"] = "red".into()),
        ("negative facet", |v| v["steps"][1]["fingers"][0]["facet"] = (-1).into()),
        ("fractional region", |v| v["steps"][1]["fingers"][0]["region"] = 1.5.into()),
        ("position with 3 numbers", |v| v["steps"][1]["fingers"][0]["position"] = serde_json::json!([0.0, 0.0, 0.0])),
        ("pose with 2 numbers", |v| v["steps"][1]["pose"] = serde_json::json!([0.0, 0.0])),
        ("missing envelope bound", |v| {
            v["steps"][1]["fingers"][0].as_object_mut().unwrap().remove("envelope_error_bound");
        }),
        ("missing environment facet", |v| {
            v["steps"][1]["environment"][0].as_object_mut().unwrap().remove("facet");
        }),
        ("missing nodes", |v| {
            v.as_object_mut().unwrap().remove("nodes");
        }),
        ("missing region", |v| {
            v["steps"][1]["fingers"][0].as_object_mut().unwrap().remove("region");
        }),
        ("extra finger field", |v| v["steps"][1]["fingers"][0]["speed"] = 1.0.into()),
        ("force as string", |v| v["steps"][1]["environment"][0]["force"] = "up".into()),
    ];
    for (what, edit) in edits {
        let mut v = good.clone();
        edit(&mut v);
        assert!(!errors_of(&v).is_empty(), "schema accepted: {what}");
        assert!(Solution::from_json_str(&v.to_string()).is_err(), "serde accepted: {what}");
    }
    // Both accept the reserved fields as null or absent, and a null bound.
    let mut v = good.clone();
    v["verdict"] = Value::Null;
    v["exact_bound"] = Value::Null;
    v["bound"] = Value::Null;
    assert!(errors_of(&v).is_empty());
    assert!(Solution::from_json_str(&v.to_string()).is_ok());
}
