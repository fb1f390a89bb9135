//! What describes the service: the OpenAPI document and the page, with the form's fields and
//! their choices from the schema.

use super::*;

#[tokio::test]
async fn the_openapi_document_names_every_route_and_status() {
    let r = router(app());
    let doc = call(&r, Method::GET, "/openapi.json", None).await.json();
    assert_eq!(doc["openapi"], json!("3.1.0"));
    for route in ROUTES {
        let op = &doc["paths"][route.path][route.method];
        assert_eq!(op["operationId"], json!(route.id));
        assert!(
            op["responses"][route.ok.0.to_string()].is_object(),
            "{}",
            route.path
        );
        for p in route.problems {
            assert_eq!(
                op["responses"][p.to_string()]["content"]["application/problem+json"]["schema"]
                    ["$ref"],
                json!("#/components/schemas/Problem")
            );
        }
    }
    // Every reference resolves.
    fn refs(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                if let Some(Value::String(r)) = m.get("$ref") {
                    out.push(r.clone());
                }
                m.values().for_each(|x| refs(x, out));
            }
            Value::Array(a) => a.iter().for_each(|x| refs(x, out)),
            _ => {}
        }
    }
    let mut all = Vec::new();
    refs(&doc, &mut all);
    assert!(all.len() > 20);
    for r in all {
        let name = r.strip_prefix("#/components/schemas/").unwrap();
        assert!(
            doc["components"]["schemas"][name].is_object()
                || doc["components"]["schemas"][name].is_boolean(),
            "{r}"
        );
    }
    // The request schema of solve is the config's.
    let solve_body =
        &doc["paths"]["/v1/solve"]["post"]["requestBody"]["content"]["application/json"]["schema"];
    assert_eq!(solve_body["$ref"], json!("#/components/schemas/Config"));
}

#[tokio::test]
async fn the_page_holds_the_form_with_table_1() {
    let r = router(app());
    let a = call(&r, Method::GET, "/", None).await;
    assert_eq!(a.status, StatusCode::OK);
    assert!(a.content_type.starts_with("text/html"));
    assert!(a.body.contains("id=\"solve\"") && a.body.contains("id=\"verify\""));
    assert!(!a.body.contains("__DEFAULTS__") && !a.body.contains("__APP_JS__"));
    let start = a
        .body
        .find("<script id=\"defaults\" type=\"application/json\">")
        .unwrap();
    let rest = &a.body[start..];
    let json_text = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    let d: Value = serde_json::from_str(json_text).unwrap();
    approx::assert_relative_eq!(d["system"]["tug_mass_kg"].as_f64().unwrap(), 756.0);
    approx::assert_relative_eq!(d["system"]["debris_mass_kg"].as_f64().unwrap(), 1720.0);
    assert_eq!(d["optimise"]["terms"], json!(12));
}

#[tokio::test]
async fn the_page_lists_the_choices_of_every_enumerated_field_from_the_schema() {
    let r = router(app());
    let a = call(&r, Method::GET, "/", None).await;
    let start = a
        .body
        .find("<script id=\"defaults\" type=\"application/json\">")
        .unwrap();
    let rest = &a.body[start..];
    let d: Value =
        serde_json::from_str(&rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()])
            .unwrap();
    // Independently: the values the strict reader accepts for each field.
    let accepts = |path: &str, v: &str| {
        let mut cfg = json!({});
        let keys: Vec<&str> = path.split('.').collect();
        let mut o = &mut cfg;
        for k in &keys[..keys.len() - 1] {
            o = o.as_object_mut().unwrap().entry(*k).or_insert(json!({}));
        }
        o[keys[keys.len() - 1]] = json!(v);
        tether_api::Config::from_value(cfg).is_ok()
    };
    for (path, want) in [
        ("system.tether.tension", vec!["paper", "no_compression"]),
        ("optimise.family", vec!["cosine", "odd_cosine"]),
        ("optimise.objective", vec!["peak_tension", "work"]),
        ("optimise.model", vec!["rigid", "viscoelastic"]),
    ] {
        let got: Vec<&str> = d["choices"][path]
            .as_array()
            .unwrap_or_else(|| panic!("{path}: {}", d["choices"]))
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        let mut sorted = got.clone();
        sorted.sort_unstable();
        let mut want = want;
        want.sort_unstable();
        assert_eq!(sorted, want, "{path}");
        assert!(!accepts(path, "no-such-value"), "{path}");
    }
    for path in [
        "system.tether.tension",
        "optimise.family",
        "optimise.objective",
    ] {
        for v in d["choices"][path].as_array().unwrap() {
            assert!(accepts(path, v.as_str().unwrap()), "{path} {v}");
        }
    }
    // A numeric field is no choice.
    assert!(d["choices"].get("system.tug_mass_kg").is_none());
}
