//! The JSON API: routes, admission (a bounded pool and queue), authorisation, and errors as
//! `{"error": message}` with a 4xx for bad requests and a 500 for the server's own failures.

use super::catalog::Catalog;
use super::export::ExportFormat;
use super::request::PlanRequest;
use super::{ServeConfig, MAX_BODY, MAX_DEPTH};
use crate::cancel::{CancelSource, CancelToken};
use crate::error::Error;
use crate::planning::front::MarkedFront;
use crate::planning::settings::DEFAULT_EPS;
use crate::planning::{pareto_front_within, solve, FrontMethod, Replanner};
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path, State as Extract};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde_json::{json, Value};
use std::sync::Arc;
use tokio::sync::Semaphore;

/// What every request shares.
#[derive(Debug)]
pub struct State {
    catalog: Catalog,
    token: Option<String>,
    /// Solves running or waiting: `max_concurrent + queue` permits.
    admitted: Arc<Semaphore>,
    /// Solves running: `max_concurrent` permits.
    running: Arc<Semaphore>,
    time_limit: f64,
    memory_per_solve: u64,
}

impl State {
    /// The state of a server with `config` (already checked).
    pub fn new(config: &ServeConfig) -> crate::error::Result<Self> {
        Ok(Self {
            catalog: Catalog::new(&config.graphs, &config.models)?,
            token: config.token.clone(),
            admitted: Arc::new(Semaphore::new(config.max_concurrent + config.queue)),
            running: Arc::new(Semaphore::new(config.max_concurrent)),
            time_limit: config.time_limit,
            memory_per_solve: config.memory_limit / config.max_concurrent as u64,
        })
    }
}

impl State {
    /// `request` checked against this server's catalog and limits.
    fn job(&self, request: &PlanRequest) -> crate::error::Result<super::request::PlanJob> {
        request.check(&self.catalog, self.time_limit, self.memory_per_solve)
    }
}

type Shared = Arc<State>;

/// The routes of `agvplan serve`.
pub fn router(state: State) -> Router {
    Router::new()
        .route("/", get(super::page::page))
        .route("/api/health", get(health))
        .route("/api/graphs", get(graphs))
        .route("/api/graphs/{name}", get(graph))
        .route("/api/plan", post(plan))
        .route("/api/front", post(front))
        .route("/api/replan", post(replan))
        .route("/api/graphs/{name}/map.svg", get(graph_map))
        .route("/api/export/{format}", post(export_file))
        .route("/api/openapi.json", get(openapi))
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(Arc::new(state))
}

/// An error answer: a status and agvplan's message.
#[derive(Debug)]
pub struct ApiError {
    status: StatusCode,
    message: String,
    retry_after: Option<u32>,
}

impl ApiError {
    fn new(status: StatusCode, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
            retry_after: None,
        }
    }
}

impl From<Error> for ApiError {
    fn from(e: Error) -> Self {
        let status = match e {
            Error::Internal(_)
            | Error::Solver(_)
            | Error::Validation(_)
            | Error::Io { .. }
            | Error::Write { .. } => StatusCode::INTERNAL_SERVER_ERROR,
            Error::Interrupted => StatusCode::SERVICE_UNAVAILABLE,
            _ => StatusCode::BAD_REQUEST,
        };
        ApiError::new(status, e.to_string())
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut r = (self.status, Json(json!({ "error": self.message }))).into_response();
        if let Some(s) = self.retry_after {
            r.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        r
    }
}

type Answer = Result<Json<Value>, ApiError>;

/// `GET /api/health`.
async fn health(Extract(s): Extract<Shared>, headers: HeaderMap) -> Answer {
    authorize(&s, &headers)?;
    let busy = s.running.available_permits();
    Ok(Json(json!({
        "status": "ok",
        "version": crate::VERSION,
        "solves_free": busy,
        "queue_free": s.admitted.available_permits(),
    })))
}

/// `GET /api/graphs`: the graph and model names.
async fn graphs(Extract(s): Extract<Shared>, headers: HeaderMap) -> Answer {
    authorize(&s, &headers)?;
    Ok(Json(json!({
        "graphs": s.catalog.graph_names(),
        "models": s.catalog.model_names(),
    })))
}

/// `GET /api/graphs/{name}`: nodes (label and coordinates) and edges (node indices).
async fn graph(
    Extract(s): Extract<Shared>,
    headers: HeaderMap,
    Path(name): Path<String>,
) -> Answer {
    authorize(&s, &headers)?;
    let shared = s.clone();
    run(&s, move |_| {
        let doc = shared.catalog.graph(&name)?;
        let frame = super::export::graph_frame(&doc)?.map(|(_, f)| f);
        Ok(graph_json(&name, &doc.graph, frame))
    })
    .await
    .map(Json)
}

/// `GET /api/graphs/{name}/map.svg`: the graph's map (hillshade and edges), drawn as the
/// report draws it; 404 for a graph without a terrain.
async fn graph_map(
    Extract(s): Extract<Shared>,
    headers: HeaderMap,
    Path(name): Path<String>,
) -> Result<Response, ApiError> {
    authorize(&s, &headers)?;
    let shared = s.clone();
    let svg = run(&s, move |_| {
        super::export::map(&*shared.catalog.graph(&name)?)
    })
    .await?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response())
}

/// `POST /api/export/{format}`: the current plan (or replan) as a file the command line
/// writes: `geojson`, `nav2-route`, `nav2-graph`, `report`, `plan`.
async fn export_file(
    Extract(s): Extract<Shared>,
    headers: HeaderMap,
    Path(format): Path<String>,
    body: Bytes,
) -> Result<Response, ApiError> {
    authorize(&s, &headers)?;
    let format = ExportFormat::parse(&format).map_err(ApiError::from)?;
    let request: PlanRequest = parse_body(&body)?;
    let shared = s.clone();
    let bytes = run(&s, move |cancel| {
        let mut job = shared.job(&request)?;
        job.settings.cancel = Some(cancel);
        let doc = shared.catalog.graph(&request.graph)?;
        super::export::export(format, &request, job, &doc)
    })
    .await?;
    let (media, file) = format.file();
    let disposition = format!("attachment; filename=\"{file}\"");
    Ok((
        [
            (header::CONTENT_TYPE, media.to_string()),
            (header::CONTENT_DISPOSITION, disposition),
        ],
        bytes,
    )
        .into_response())
}

/// `POST /api/plan`: the object `agvplan solve --json` prints on the same input.
async fn plan(Extract(s): Extract<Shared>, headers: HeaderMap, body: Bytes) -> Answer {
    authorize(&s, &headers)?;
    let request = plan_body(&body)?;
    let shared = s.clone();
    run(&s, move |cancel| {
        let mut job = shared.job(&request)?;
        job.settings.cancel = Some(cancel);
        let report = solve(&job.graph, &job.mission, &job.settings)?;
        Ok(report.to_json(&job.graph))
    })
    .await
    .map(Json)
}

/// `POST /api/replan`: the object `agvplan replan --start ... --json` prints on the same
/// input: the mission planned from `start`, then the changes applied and the rest planned
/// from `current` by the [`crate::planning::Replanner`], reusing the first plan's searches.
async fn replan(Extract(s): Extract<Shared>, headers: HeaderMap, body: Bytes) -> Answer {
    authorize(&s, &headers)?;
    let request: PlanRequest = parse_body(&body)?;
    let shared = s.clone();
    run(&s, move |cancel| {
        let mut job = shared.job(&request)?;
        let changes = request.replan_request(&job)?;
        job.settings.cancel = Some(cancel);
        let mut planner = Replanner::new(job.graph, &job.settings)?;
        planner.plan(&job.mission)?;
        let (_, report) = planner.replan(&changes)?;
        Ok(report.to_json(planner.graph()))
    })
    .await
    .map(Json)
}

/// A plan or front request: the replanning fields belong to `/api/replan`.
fn plan_body(body: &[u8]) -> Result<PlanRequest, ApiError> {
    let request: PlanRequest = parse_body(body)?;
    if request.is_replan() {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            "current, visited, block, recost and add_mandatory belong to /api/replan",
        ));
    }
    Ok(request)
}

/// `POST /api/front`: the document `agvplan pareto` writes on the same input.
async fn front(Extract(s): Extract<Shared>, headers: HeaderMap, body: Bytes) -> Answer {
    authorize(&s, &headers)?;
    let request = plan_body(&body)?;
    let shared = s.clone();
    run(&s, move |cancel| {
        let job = shared.job(&request)?;
        let limit = job.settings.memory_limit;
        let front = pareto_front_within(
            &job.graph,
            &job.mission,
            FrontMethod::Auto,
            limit,
            job.settings.time_limit,
            Some(cancel),
        )?;
        let eps = request.eps.unwrap_or(DEFAULT_EPS);
        let marked = MarkedFront::new(&job.graph, &job.mission, front, eps, job.settings.probe)?;
        Ok(marked.to_json(&job.graph))
    })
    .await
    .map(Json)
}

/// `GET /api/openapi.json`.
async fn openapi(Extract(s): Extract<Shared>, headers: HeaderMap) -> Answer {
    authorize(&s, &headers)?;
    Ok(Json(super::page::openapi()))
}

/// Runs `work` on the blocking pool within the admission limits: `503` with `Retry-After`
/// when the queue is full; a panic answers `500` and the server goes on. `work` gets the
/// request's cancel token: a client that goes away drops this future and with it the
/// source, which stops the request's solve (and no other); its solve slot is free once the
/// solve has returned.
async fn run<T: Send + 'static>(
    s: &Shared,
    work: impl FnOnce(CancelToken) -> crate::error::Result<T> + Send + 'static,
) -> Result<T, ApiError> {
    let Ok(_admitted) = s.admitted.clone().try_acquire_owned() else {
        let mut e = ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "the server is busy: every solve slot and queue place is taken",
        );
        e.retry_after = Some(1);
        return Err(e);
    };
    let running =
        s.running.clone().acquire_owned().await.map_err(|_| {
            ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is stopping")
        })?;
    let source = CancelSource::new();
    let token = source.token();
    let joined = tokio::task::spawn_blocking(move || {
        let _running = running;
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(token)))
    })
    .await;
    drop(source);
    match joined {
        Ok(Ok(Ok(value))) => Ok(value),
        Ok(Ok(Err(e))) => Err(e.into()),
        Ok(Err(_)) | Err(_) => Err(ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "the request failed inside agvplan (a bug); the server goes on",
        )),
    }
}

/// The bearer token, compared in constant time, when the server has one.
fn authorize(s: &State, headers: &HeaderMap) -> Result<(), ApiError> {
    let Some(token) = &s.token else {
        return Ok(());
    };
    let given = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .unwrap_or("");
    if constant_time_eq(given.as_bytes(), token.as_bytes()) {
        Ok(())
    } else {
        Err(ApiError::new(
            StatusCode::UNAUTHORIZED,
            "missing or wrong bearer token",
        ))
    }
}

/// Equal bytes, in a time that depends on the lengths only.
pub fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    let mut diff = a.len() ^ b.len();
    for i in 0..a.len().max(b.len()) {
        let x = a.get(i).copied().unwrap_or(0);
        let y = b.get(i).copied().unwrap_or(0);
        diff |= usize::from(x ^ y);
    }
    diff == 0
}

/// A request body as JSON, refused if nested deeper than [`MAX_DEPTH`].
fn parse_body<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    if json_depth(body) > MAX_DEPTH {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            format!("the JSON is nested deeper than {MAX_DEPTH}"),
        ));
    }
    serde_json::from_slice(body)
        .map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, format!("not a valid request: {e}")))
}

/// The deepest nesting of arrays and objects in JSON text (strings skipped).
pub fn json_depth(text: &[u8]) -> usize {
    let (mut depth, mut deepest, mut in_string, mut escaped) = (0usize, 0usize, false, false);
    for &c in text {
        if in_string {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
            continue;
        }
        match c {
            b'"' => in_string = true,
            b'[' | b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    deepest
}

/// A graph for the page: nodes with coordinates, the input's edges by node index.
fn graph_json(
    name: &str,
    g: &crate::graph::Graph,
    frame: Option<crate::plot::frame::MapFrame>,
) -> Value {
    let position = g.input_node_positions();
    let nodes: Vec<Value> = g
        .node_ids()
        .filter(|&v| !g.is_subdivision(v))
        .map(|v| {
            let c = g.node(v).coords;
            // Where the map draws the node (the report's frame), when the graph has one.
            let px = frame.zip(c).map(|(f, c)| f.px(c[0], c[1]));
            json!({ "label": g.label(v), "x": c.map(|c| c[0]), "y": c.map(|c| c[1]),
                    "px": px.map(|p| [p.0, p.1]) })
        })
        .collect();
    let edges: Vec<Value> = g
        .input_edges()
        .into_iter()
        .map(|(e, u, v)| json!([position[u.index()], position[v.index()], g.distance(e)]))
        .collect();
    json!({
        "name": name,
        "nodes": nodes,
        "edges": edges,
        "preferences": g.has_preferences(),
        "map": frame.map(|f| { let (w, h) = f.size(); json!({"width": w, "height": h}) }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_request_answers_500_and_the_next_is_served() {
        let config = ServeConfig {
            graphs: "instances".into(),
            models: "results".into(),
            ..ServeConfig::default()
        };
        let s: Shared = Arc::new(State::new(&config).unwrap());
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        runtime.block_on(async {
            let failed = run(&s, |_| -> crate::error::Result<Value> { panic!("a bug") }).await;
            assert_eq!(
                failed.unwrap_err().status,
                StatusCode::INTERNAL_SERVER_ERROR
            );
            assert_eq!(run(&s, |_| Ok(json!(1))).await.unwrap(), json!(1));
        });
        assert_eq!(s.running.available_permits(), config.max_concurrent);
    }

    #[test]
    fn depth_counts_nesting_outside_strings() {
        assert_eq!(json_depth(br#"{"a": [1, {"b": "[[[["}]}"#), 3);
        assert_eq!(json_depth(br#""\"[""#), 0);
        assert_eq!(json_depth(&[b'['; 100]), 100);
    }

    #[test]
    fn tokens_compare_whole() {
        assert!(constant_time_eq(b"abcdef", b"abcdef"));
        assert!(!constant_time_eq(b"abcdef", b"abcdeg"));
        assert!(!constant_time_eq(b"abc", b"abcdef"));
        assert!(!constant_time_eq(b"", b"x"));
    }
}
