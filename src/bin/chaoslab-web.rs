//! The browser build's entry point: `web/build.sh` compiles this binary to wasm32 and
//! wasm-bindgen calls `main` when the page loads it. Natively it only says where to look.

#[cfg(target_arch = "wasm32")]
fn main() {
    chaoslab::web::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    eprintln!(
        "chaoslab-web is the browser build: run `web/build.sh` and serve `web/dist` \
         (see README, \"The lab in the browser\"). For the native lab run `chaoslab`."
    );
    std::process::ExitCode::FAILURE
}
