//! The JSON state the page reports (`window.casimir.state()`): the cloud,
//! the typed system, a system on ℝⁿ, the layout, the cameras and the
//! theme's name.

use super::*;

impl CasimirApp {
    /// The cloud as the page's `state().cloud` reports it:
    /// `{ n, path: "gpu" | "cpu", settled, fractions: { "+3": …, "cycle": … },
    /// t, median_t_settle, capped_from, gpu_refused }` (`gpu_refused`: why a
    /// cloud asked for the GPU runs on the CPU, or null), or null without a
    /// cloud (with `{ error }` when the requested one could not be made).
    #[must_use]
    pub fn cloud_state(&self) -> serde_json::Value {
        match (&self.cloud, &self.cloud_error) {
            (Some(c), _) => {
                let fractions: serde_json::Map<String, serde_json::Value> = c
                    .fractions()
                    .into_iter()
                    .map(|(label, f)| (label, serde_json::json!(f)))
                    .collect();
                serde_json::json!({
                    "n": c.len(),
                    "path": c.path.name(),
                    "settled": c.stats.settled(),
                    "fractions": fractions,
                    "t": c.stats_t,
                    "median_t_settle": c.stats.median_t_settle,
                    "capped_from": c.capped_from,
                    "gpu_refused": c.gpu_refused,
                })
            }
            (None, Some(e)) => serde_json::json!({ "error": e }),
            (None, None) => serde_json::Value::Null,
        }
    }

    /// The theme in use: `"light"` or `"dark"` (the page's `state().theme`).
    #[must_use]
    pub fn theme_name(&self) -> &'static str {
        if self.options.dark { "dark" } else { "light" }
    }

    /// A custom system as the page's `state().system` reports it:
    /// `{ H, K, phi, parameters: { name: value }, equilibria: [{ x,
    /// eigenvalues, stability }] | null }`, or null for the rigid body.
    #[must_use]
    pub fn system_state(&self) -> serde_json::Value {
        let Some(spec) = self.run.r3().and_then(Run::spec) else {
            return serde_json::Value::Null;
        };
        let parameters: serde_json::Map<String, serde_json::Value> = spec
            .parameters
            .iter()
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        let equilibria = self.levels.equilibria.as_ref().map(|list| {
            list.iter()
                .map(|e| {
                    serde_json::json!({
                        "x": e.x,
                        "eigenvalues": e.eigenvalues,
                        "stability": e.stability.label(),
                    })
                })
                .collect::<Vec<_>>()
        });
        serde_json::json!({
            "H": spec.hamiltonian,
            "K": spec.casimir,
            "phi": spec.phi,
            "parameters": parameters,
            "equilibria": equilibria,
        })
    }

    /// A system on ℝⁿ as the page's `state().rn` reports it: `{ structure,
    /// preset, variables, t, x, H, C, K, H_drift, error, critical: [{ x,
    /// eigenvalues, stability, at_rest }], checks: [{ claim, status }] }`,
    /// or null without one.
    #[must_use]
    pub fn rn_state(&self) -> serde_json::Value {
        let Some(rn) = self.run.rn() else {
            return serde_json::Value::Null;
        };
        let (first, now) = (&rn.samples[0], rn.current());
        let critical: Vec<serde_json::Value> = rn
            .critical
            .iter()
            .map(|c| {
                serde_json::json!({
                    "x": c.x,
                    "eigenvalues": c.eigenvalues,
                    "stability": c.stability.label(),
                    "at_rest": c.at_rest(),
                })
            })
            .collect();
        serde_json::json!({
            "structure": rn.setting.structure,
            "preset": rn.setting.preset,
            "variables": rn.system.names(),
            "t": now.t,
            "x": now.x,
            "H": now.h,
            "C": now.c,
            "K": now.k,
            "H_drift": (now.h - first.h).abs() / first.h.abs().max(1e-300),
            "error": rn.error,
            "critical": critical,
            "checks": rn.checks.iter().map(|c| serde_json::json!({
                "claim": c.claim,
                "status": c.status.to_string(),
            })).collect::<Vec<_>>(),
        })
    }

    /// The page's `state().layout`: `{ mode: "desktop" | "tablet" | "phone",
    /// panel: "side" | "drawer", views: "side by side" | "stacked" | "one",
    /// view: [w, h], coarse_pointer }` with the 3D area's size in points (CSS
    /// px in the page).
    #[must_use]
    pub fn layout_state(&self) -> serde_json::Value {
        let views = match self.layout {
            _ if self.shown_run().one_view() => "one",
            Layout::Desktop => "side by side",
            Layout::Tablet => "stacked",
            Layout::Phone => "one",
        };
        serde_json::json!({
            "mode": self.layout.name(),
            "panel": if self.layout.has_drawer() { "drawer" } else { "side" },
            "views": views,
            "view": self.view_size,
            "coarse_pointer": self.coarse_pointer,
        })
    }

    /// The page's `state().fate_map`: `{ shown, done: [rows, cols] | null,
    /// computing: [rows, cols] | null, progress: [classified, to classify],
    /// finished, stopped, path: "gpu" | "cpu", certified: [...] }` (the last
    /// complete grid, the one being computed, whether a GPU batch is running
    /// now, and Theorem 3.4's certified neighbourhoods:
    /// `FateMapJob::certified_state`). For a typed system: `{ shown, typed:
    /// true, done: [rows, cols] | null, counts: [per code 0…7] | null,
    /// computing: [rows, cols] | null, finished }` (its map on the level).
    /// On ℝⁿ: `{ kind: "slice", axes, shown, done, followed, fractions,
    /// computing, error, finished, certified }`
    /// ([`crate::rn::fate_map::RnFateMap::state`]; `certified`: each stable
    /// point's neighbourhood as the slice window shows it, `{ fate,
    /// casimir_bound, through, cells, cells_on_level, cut }`, empty until
    /// the window has been drawn).
    #[must_use]
    pub fn fate_map_state(&self) -> serde_json::Value {
        let mut state = self.shown_run().fates_state(self);
        state["shown"] = serde_json::json!(self.options.fate_map);
        state
    }

    /// The page's `state().camera`: the momentum view's `{ yaw, pitch,
    /// distance, target }` (the target in scene radii, panned from the origin).
    #[must_use]
    pub fn camera_state(&self) -> serde_json::Value {
        let c = &self.momentum_camera;
        serde_json::json!({
            "yaw": c.yaw,
            "pitch": c.pitch,
            "distance": c.distance,
            "target": [c.target.x, c.target.y, c.target.z],
        })
    }
}
