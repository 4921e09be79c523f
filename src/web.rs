//! The browser entry point and the `window.casimir` handle.
//!
//! `web/index.html` loads the module, creates a [`WebHandle`] and calls
//! [`WebHandle::start`] on the canvas; eframe's `WebRunner` then drives the same
//! [`CasimirApp`] as the desktop. The page has two builds of this module, one
//! backend each (the `webgpu` and `webgl` features, `scripts/web.sh`);
//! `web/main.js` fetches the WebGPU one where `navigator.gpu` gives an adapter
//! and the WebGL2 one otherwise. The setting is read from
//! the URL hash at start ([`crate::setting::hash`]) and written back with
//! `history.replaceState` after every accepted edit, so a copied link reproduces
//! the run. The page's tests and scripts read [`WebHandle::state`] and call
//! [`WebHandle::set_hash`].

use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::*;

use crate::app::CasimirApp;
use crate::setting::hash;

/// The handle the page holds; exported to JavaScript.
#[wasm_bindgen]
pub struct WebHandle {
    runner: eframe::WebRunner,
}

fn current_hash() -> String {
    web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .unwrap_or_default()
}

fn base_url() -> String {
    web_sys::window()
        .and_then(|w| {
            let l = w.location();
            Some(format!("{}{}", l.origin().ok()?, l.pathname().ok()?))
        })
        .unwrap_or_default()
}

/// Whether the page's main pointer is a finger (CSS `pointer: coarse`).
fn coarse_pointer() -> bool {
    web_sys::window()
        .and_then(|w| w.match_media("(pointer: coarse)").ok().flatten())
        .is_some_and(|m| m.matches())
}

fn write_hash(text: &str) {
    if let Some(history) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(text));
    }
}

/// Starts the page's recorder (`window.casimirRecord` in `main.js`).
fn record(seconds: f64, name: &str) -> Result<String, String> {
    let window = web_sys::window().ok_or("no window")?;
    let f = js_sys::Reflect::get(&window, &JsValue::from_str("casimirRecord"))
        .ok()
        .and_then(|f| f.dyn_into::<js_sys::Function>().ok())
        .ok_or("the page has no recorder")?;
    f.call2(
        &JsValue::NULL,
        &JsValue::from_f64(seconds),
        &JsValue::from_str(name),
    )
    .map_err(|e| format!("recording failed: {e:?}"))?;
    Ok(format!("recording {seconds:.0} s to {name}…"))
}

/// Downloads an export: a Blob, an object URL and a click on a temporary link.
fn download(name: &str, mime: &str, bytes: Vec<u8>) -> Result<String, String> {
    let fail = |e: JsValue| format!("download failed: {e:?}");
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes.as_slice()));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(fail)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(fail)?;
    let link: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(fail)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_owned())?;
    link.set_href(&url);
    link.set_download(name);
    link.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(format!("downloaded {name} ({} bytes)", bytes.len()))
}

/// Applies a hash to the app ([`CasimirApp::load_hash`]) and writes the
/// resulting link back to the address bar.
fn apply_hash(app: &mut CasimirApp, text: &str) {
    app.load_hash(text);
    write_hash(&hash::format(&app.edit.raw));
}

#[wasm_bindgen]
impl WebHandle {
    /// Installs the panic handler.
    #[wasm_bindgen(constructor)]
    #[expect(
        clippy::new_without_default,
        reason = "wasm-bindgen constructors take no Default"
    )]
    pub fn new() -> Self {
        eframe::WebLogger::init(log::LevelFilter::Warn).ok();
        Self {
            runner: eframe::WebRunner::new(),
        }
    }

    /// Starts the app on `canvas`.
    ///
    /// # Errors
    /// No WebGPU or WebGL2, or the app failed to start.
    pub async fn start(&self, canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
        let options = eframe::WebOptions::default();
        self.runner
            .start(
                canvas,
                options,
                Box::new(|cc| {
                    let mut app = CasimirApp::paper();
                    app.base_url = base_url();
                    app.coarse_pointer = coarse_pointer();
                    if let Some(rs) = &cc.wgpu_render_state {
                        app.backend = backend_name(rs.adapter.get_info().backend).to_owned();
                    }
                    app.on_setting_change = Some(Box::new(|raw| write_hash(&hash::format(raw))));
                    app.on_export = Some(Box::new(download));
                    app.on_record = Some(Box::new(record));
                    let text = current_hash();
                    if !text.trim_start_matches('#').is_empty() {
                        apply_hash(&mut app, &text);
                    } else {
                        write_hash(&hash::format(&app.edit.raw));
                    }
                    Ok(Box::new(app))
                }),
            )
            .await
    }

    /// The current state as a plain object: [`CasimirApp::page_state`].
    pub fn state(&self) -> JsValue {
        let Some(app) = self.runner.app_mut::<CasimirApp>() else {
            return JsValue::NULL;
        };
        // The top level describes the system shown (CasimirApp::shown_state);
        // serde_json writes every string escaped and every number valid (a
        // non-finite one, which the run's guards should never let through,
        // becomes null rather than breaking the whole object).
        let state = app.page_state();
        js_sys::JSON::parse(&state.to_string()).unwrap_or(JsValue::NULL)
    }

    /// Applies a hash string as if the page had been loaded with it.
    #[wasm_bindgen(js_name = setHash)]
    pub fn set_hash(&self, text: &str) {
        if let Some(mut app) = self.runner.app_mut::<CasimirApp>() {
            apply_hash(&mut app, text);
        }
    }

    /// Exports the run as `kind` (`"png"`, `"csv"`, `"json"` or `"fates"`),
    /// as the panel's buttons do: a download with a name that says what it
    /// is. For a PNG, `option` is the scale (1–4, the panel's choice where
    /// absent; above 1 renders the 3D views at that many times the pixels),
    /// taken from the next frame. For CSV and JSON it is the sampling: rows
    /// per time unit (1–1000) or `"steps"` (every accepted step), remembered
    /// in the link as `samples=` (the panel's choice where absent).
    ///
    /// # Errors
    /// An unknown kind, an option out of range, or the app is not running.
    #[wasm_bindgen(js_name = exportFile)]
    pub fn export_file(&self, kind: &str, option: JsValue) -> Result<(), JsValue> {
        use crate::export::Kind;
        let kind = Kind::parse(kind).map_err(|e| JsValue::from_str(&e))?;
        let mut app = self
            .runner
            .app_mut::<CasimirApp>()
            .ok_or_else(|| JsValue::from_str("the app is not running"))?;
        let given = !(option.is_undefined() || option.is_null());
        let text = option
            .as_f64()
            .map(|v| v.to_string())
            .or_else(|| option.as_string())
            .unwrap_or_default();
        match kind {
            Kind::Png if given => {
                let scale = text
                    .parse::<u32>()
                    .ok()
                    .filter(|s| (1..=crate::app::MAX_PNG_SCALE).contains(s))
                    .ok_or_else(|| {
                        JsValue::from_str(&format!(
                            "scale {text}: the PNG's scale is a whole number from 1 to {}",
                            crate::app::MAX_PNG_SCALE
                        ))
                    })?;
                app.png_scale = scale;
            }
            Kind::Csv | Kind::Json if given => {
                let sampling = crate::setting::sampling::Sampling::parse(&text)
                    .map_err(|e| JsValue::from_str(&e))?;
                if sampling != app.edit.raw.sampling {
                    app.edit.raw.sampling = sampling;
                    write_hash(&hash::format(&app.edit.raw));
                }
            }
            _ => {}
        }
        let Some(ctx) = app.ctx.clone() else {
            return Err(JsValue::from_str("the app has not drawn a frame yet"));
        };
        app.export(&ctx, kind);
        match &app.export_message {
            Some(m) if m.starts_with("export failed") => Err(JsValue::from_str(m)),
            _ => Ok(()),
        }
    }

    /// The file name of a recording of the current run.
    #[wasm_bindgen(js_name = recordingName)]
    pub fn recording_name(&self) -> String {
        self.runner
            .app_mut::<CasimirApp>()
            .map_or_else(|| "casimir.webm".to_owned(), |app| app.recording_name())
    }

    /// The gallery's hashes, in the panel's order.
    pub fn gallery(&self) -> Vec<String> {
        crate::setting::gallery::GALLERY
            .iter()
            .map(|e| e.hash.to_owned())
            .collect()
    }

    /// Whether the app has panicked.
    #[wasm_bindgen(js_name = hasPanicked)]
    pub fn has_panicked(&self) -> bool {
        self.runner.has_panicked()
    }

    /// The panic message, if the app has panicked.
    #[wasm_bindgen(js_name = panicMessage)]
    pub fn panic_message(&self) -> Option<String> {
        self.runner.panic_summary().map(|s| s.message())
    }
}

fn backend_name(backend: wgpu::Backend) -> &'static str {
    match backend {
        wgpu::Backend::BrowserWebGpu => "webgpu",
        wgpu::Backend::Gl => "webgl2",
        _ => "other",
    }
}
