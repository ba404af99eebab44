//! Without a display the viewer must return an error naming the problem, not panic.
//! Own test binary: it edits the process environment and winit allows one event loop.

#[test]
fn viewer_without_display_is_a_clear_error() {
    std::env::remove_var("DISPLAY");
    std::env::remove_var("WAYLAND_DISPLAY");
    std::env::remove_var("WAYLAND_SOCKET");
    let err = lumel_viewer::run_viewer(lumel_scene::Scene::default(), Default::default())
        .expect_err("no display: run_viewer must fail");
    assert!(matches!(err, lumel_render::RenderError::NoDisplay(_)), "{err:?}");
    assert!(err.to_string().contains("display"), "{err}");
}
