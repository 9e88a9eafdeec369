//! The planner page (`GET /`): one HTML document with its script inline, offline (the
//! Content-Security-Policy lets it run only its own script, by its SHA-256, and talk only to
//! its own server), and the OpenAPI document of the API.

use axum::http::header;
use axum::response::{IntoResponse, Response};
use base64::Engine as _;
use serde_json::{json, Value};
use sha2::Digest;
use std::sync::OnceLock;

/// The page's markup; `__SCRIPT__` and `__CSP__` are filled in.
const HTML: &str = include_str!("page.html");
/// The page's own script. Everything from the graph (labels) is written with `textContent`
/// or as an attribute value, never as markup.
const SCRIPT: &str = include_str!("page.js");

/// The page and its Content-Security-Policy, made once.
fn built() -> &'static (String, String) {
    static PAGE: OnceLock<(String, String)> = OnceLock::new();
    PAGE.get_or_init(|| {
        // The report's front chart, then the page's script.
        let chart = crate::plot::report::FRONT_CHART_SCRIPT;
        let script = format!("\n{chart}\n{SCRIPT}\n");
        let hash = base64::engine::general_purpose::STANDARD.encode(sha2::Sha256::digest(script.as_bytes()));
        let csp = format!(
            "default-src 'none'; script-src 'sha256-{hash}'; style-src 'unsafe-inline'; connect-src 'self'; img-src 'self' data:; base-uri 'none'; form-action 'none'"
        );
        let html = HTML.replace("__CSP__", &csp).replace("\n__SCRIPT__\n", &script);
        (html, csp)
    })
}

/// `GET /`.
pub async fn page() -> Response {
    let (html, csp) = built();
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8".to_string()),
            (header::CONTENT_SECURITY_POLICY, csp.clone()),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff".to_string()),
        ],
        html.clone(),
    )
        .into_response()
}

/// The OpenAPI 3.1 document of the API.
pub fn openapi() -> Value {
    let plan_request = json!({
        "type": "object",
        "required": ["graph", "start", "end"],
        "additionalProperties": false,
        "properties": {
            "graph": {"type": "string", "description": "a graph of --graphs, by name"},
            "start": {"type": "string"}, "end": {"type": "string"},
            "mandatory": {"oneOf": [{"type": "array", "items": {"type": "string"}}, {"const": "all"}]},
            "objective": {"enum": ["distance", "lex", "probe", "weighted"]},
            "eps": {"type": "number", "minimum": 0}, "lambda": {"type": "number", "minimum": 0},
            "probe": {"enum": ["greedy", "ordered", "exact"]},
            "weather": {"type": "array", "items": {"type": "integer", "minimum": 0, "maximum": 10}, "minItems": 3, "maxItems": 3},
            "model": {"type": "string", "description": "a learner of --models, by name"},
            "oracle": {"type": "boolean"},
            "cost": {"enum": ["expected", "binary", "neglog"]},
            "engine": {"enum": ["auto", "dp", "reduced", "full", "scalar-dp"]},
            "time_limit": {"type": "number", "exclusiveMinimum": 0},
            "current": {"type": "string", "description": "replan only: where the vehicle is"},
            "visited": {"type": "array", "items": {"type": "string"}, "description": "replan only"},
            "block": {"type": "array", "items": {"type": "string"}, "description": "replan only: edges U:V"},
            "recost": {"type": "array", "items": {"type": "string"}, "description": "replan only: U:V=COST"},
            "add_mandatory": {"type": "array", "items": {"type": "string"}, "description": "replan only"}
        }
    });
    let answer = |what: &str| json!({"description": what, "content": {"application/json": {"schema": {"type": "object"}}}});
    let error = json!({"description": "bad request, unauthorised, busy (Retry-After) or a failure: {\"error\": message}"});
    let post = |summary: &str, what: &str| json!({"post": {"summary": summary, "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/PlanRequest"}}}}, "responses": {"200": answer(what), "4XX": error, "5XX": error}}});
    json!({
        "openapi": "3.1.0",
        "info": {"title": "agvplan", "version": crate::VERSION},
        "paths": {
            "/api/health": {"get": {"summary": "liveness and free solve slots", "responses": {"200": answer("status")}}},
            "/api/graphs": {"get": {"summary": "graph and model names", "responses": {"200": answer("names")}}},
            "/api/graphs/{name}": {"get": {"summary": "a graph's nodes and edges", "parameters": [{"name": "name", "in": "path", "required": true, "schema": {"type": "string"}}], "responses": {"200": answer("the graph"), "4XX": error}}},
            "/api/plan": post("plan a mission", "what `agvplan solve --json` prints"),
            "/api/front": post("the exact Pareto front", "what `agvplan pareto` writes"),
            "/api/replan": post("replan from where the vehicle is, after changes", "what `agvplan replan --start ... --json` prints"),
            "/api/export/{format}": {"post": {"summary": "the plan (or replan) as a file", "parameters": [{"name": "format", "in": "path", "required": true, "schema": {"enum": ["geojson", "nav2-route", "nav2-graph", "report", "plan"]}}], "requestBody": {"required": true, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/PlanRequest"}}}}, "responses": {"200": {"description": "the file, as an attachment"}, "4XX": error, "5XX": error}}},
            "/api/graphs/{name}/map.svg": {"get": {"summary": "the graph's map (hillshade and edges, the report's drawing)", "parameters": [{"name": "name", "in": "path", "required": true, "schema": {"type": "string"}}], "responses": {"200": {"description": "SVG", "content": {"image/svg+xml": {}}}, "4XX": error}}}
        },
        "components": {
            "schemas": {"PlanRequest": plan_request},
            "securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}}
        }
    })
}
