//! What one route is: its method, path, types and handler. The table of every route
//! ([`crate::routes::ROUTES`]) is built from these; the router and the OpenAPI document are
//! built from the table.

use std::sync::Arc;

use axum::routing::MethodRouter;
use schemars::{JsonSchema, Schema, SchemaGenerator};

use crate::state::App;

/// A schema from a generator (`$ref` into the document's components).
pub type SchemaFn = fn(&mut SchemaGenerator) -> Schema;

/// The schema of `T`.
pub fn schema<T: JsonSchema>(g: &mut SchemaGenerator) -> Schema {
    g.subschema_for::<T>()
}

/// An SVG image.
pub fn svg(_: &mut SchemaGenerator) -> Schema {
    schemars::json_schema!({"type": "string", "description": "An SVG document."})
}

/// Any JSON document (a job's result: the CLI's JSON of its kind).
pub fn any_json(_: &mut SchemaGenerator) -> Schema {
    schemars::json_schema!({"description": "The job's result: exactly the CLI's JSON for its kind."})
}

/// Text.
pub fn text(_: &mut SchemaGenerator) -> Schema {
    schemars::json_schema!({"type": "string"})
}

/// One route.
pub struct Route {
    /// `get`, `post` or `delete`.
    pub method: &'static str,
    /// Its path (axum's and OpenAPI's `{param}` syntax).
    pub path: &'static str,
    /// Its OpenAPI operation id.
    pub id: &'static str,
    /// What it does.
    pub summary: &'static str,
    /// Whether it is under `/v1` (the token applies).
    pub v1: bool,
    /// The request body's schema (JSON), if it takes one.
    pub body: Option<SchemaFn>,
    /// The query's schema (an object whose properties are the parameters).
    pub query: Option<SchemaFn>,
    /// The success status and its content types with schemas.
    pub ok: (u16, &'static [(&'static str, SchemaFn)]),
    /// The problem statuses it may answer.
    pub problems: &'static [u16],
    /// The handler.
    pub handler: fn() -> MethodRouter<Arc<App>>,
}
