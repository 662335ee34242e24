//! Opens the factory report in headless Chromium (Debian's `chromium`) and
//! checks that the page logs nothing to the console and shows the workspace
//! and the timeline. Ignored by default: it needs the browser.
//!
//! ```sh
//! cargo test -p mend-run --test chromium -- --ignored
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> PathBuf {
    let found = ["chromium", "chromium-browser"].into_iter().find_map(|name| {
        let out = Command::new("which").arg(name).output().ok()?;
        let path = String::from_utf8(out.stdout).ok()?;
        let path = path.trim();
        (out.status.success() && !path.is_empty()).then(|| PathBuf::from(path))
    });
    found.unwrap_or_else(|| panic!("no chromium on PATH (apt-get install chromium)"))
}

/// The page's DOM after loading, and the console messages Chromium logged.
fn open(page: &Path, profile: &Path) -> (String, Vec<String>) {
    let out = Command::new(chromium())
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0", "--dump-dom"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs");
    assert!(out.status.success(), "chromium failed: {}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let console = stderr.lines().filter(|l| l.contains(":CONSOLE")).map(str::to_string).collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

#[test]
#[ignore = "needs Debian's chromium"]
fn the_factory_report_loads_without_console_errors() {
    let scenario = mend_world::load(&mend_test_support::example("factory.toml"), None).unwrap();
    let log = mend_run::read_log(&mend_test_support::data("run/factory.jsonl")).unwrap();
    let dir = std::env::temp_dir().join(format!("mend-run-chromium-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("run.html");
    std::fs::write(&page, mend_run::render_report(&scenario, &log.events)).unwrap();

    // The check itself must see errors: a page whose script throws.
    let bad = dir.join("bad.html");
    std::fs::write(&bad, "<!DOCTYPE html><html><body><script>undefinedFunction();</script></body></html>").unwrap();
    let (_, console) = open(&bad, &dir.join("profile-bad"));
    assert!(console.iter().any(|l| l.contains("undefinedFunction")), "the console check sees nothing: {console:?}");

    let (dom, console) = open(&page, &dir.join("profile"));
    assert!(console.is_empty(), "console messages: {console:#?}");
    assert!(dom.contains(r#"<svg class="workspace""#), "no workspace in the DOM");
    assert!(dom.contains(r#"<svg class="timeline""#), "no timeline in the DOM");
    assert!(dom.contains("Recovery stage times"));
    let _ = std::fs::remove_dir_all(&dir);
}
