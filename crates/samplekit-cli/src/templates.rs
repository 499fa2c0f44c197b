//! The report's HTML from templates (minijinja, in `templates/`, compiled into the binary):
//! values are escaped by the engine; only the report's own markup (section bodies, figure
//! paths it made) is passed as safe.

use crate::error::CliError;
use minijinja::Environment;
use std::sync::OnceLock;

fn env() -> Result<&'static Environment<'static>, CliError> {
    static ENV: OnceLock<Result<Environment<'static>, String>> = OnceLock::new();
    let env = ENV.get_or_init(|| {
        let mut env = Environment::new();
        for (name, text) in [
            ("page.html", include_str!("../templates/page.html")),
            ("gallery.html", include_str!("../templates/gallery.html")),
            ("renders.html", include_str!("../templates/renders.html")),
            ("cornell.html", include_str!("../templates/cornell.html")),
            (
                "convergence.html",
                include_str!("../templates/convergence.html"),
            ),
            ("theory.html", include_str!("../templates/theory.html")),
            ("study.html", include_str!("../templates/study.html")),
            (
                "study-settings.html",
                include_str!("../templates/study-settings.html"),
            ),
        ] {
            env.add_template(name, text)
                .map_err(|e| format!("template {name}: {e}"))?;
        }
        Ok(env)
    });
    env.as_ref().map_err(|e| CliError::Message(e.clone()))
}

/// Template `name` rendered with `ctx`.
pub fn render(name: &str, ctx: minijinja::Value) -> Result<String, CliError> {
    let fail = |e: minijinja::Error| CliError::Message(format!("template {name}: {e}"));
    env()?
        .get_template(name)
        .map_err(fail)?
        .render(ctx)
        .map_err(fail)
}
