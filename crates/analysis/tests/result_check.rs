//! The result check of every written table (runner::check_text / check_table): a unit test of
//! src/runner.rs once, here because the library's own test harness is off (docs/BUILD.md).

use myodyn_analysis::runner::{check_table, check_text};
use myodyn_report::Table;

/// The result check finds an implausible value or an unexplained NaN wherever it is written
/// (exponent or not, CRLF lines, last line without a newline), names its column and row, and
/// passes ordinary tables and explained NaN.
#[test]
fn check_text_finds_what_is_out_of_range() {
    let ok = "time,a,b\n0,1.5,-999999.9\n0.01,2e-3,123456.789\n";
    assert!(check_text("t.csv", ok, false).is_ok());
    for (text, col, row) in [
        ("time,a,b\n0,1.5,1000000.0\n", "b", 1),
        ("time,a,b\n0,1.5,2\n0.1,-1.2e6,3\n", "a", 2),
        ("time,a,b\r\n0,1,2\r\n0.1,3,1e7\r\n", "b", 2),
        ("time,a,b\n0,1,2\n0.1,3,-12345678", "b", 2),
        ("time,a,b\n0,NaN,2\n", "a", 1),
    ] {
        let e = check_text("t.csv", text, false).unwrap_err().to_string();
        assert!(e.contains(&format!("column '{col}', row {row}")), "{text:?}: {e}");
    }
    assert!(check_text("t.csv", "time,a\n0,NaN\n", true).is_ok(), "explained NaN");
    assert!(check_text("t.csv", "time,label\n0,knee\n", false).is_ok(), "text is not a number");
    // a kept table gets the verdict and the message of its text
    for (a, b, nan_ok) in [(1.5, 2.0, false), (1.5, 1e6, false), (-2e7, 3.0, false), (f64::NAN, 1.0, false), (f64::NAN, 1.0, true), (0.5, f64::INFINITY, false)] {
        let mut t = Table::new("t", vec![0.0, 0.01]);
        t.push("a", vec![0.25, a]);
        t.push("b", vec![-1.0, b]);
        let text = format!("time,a,b\n0,0.25,-1\n0.01,{},{}\n", zmij::Buffer::new().format(a), zmij::Buffer::new().format(b));
        let (x, y) = (check_table("t.csv", &t, nan_ok), check_text("t.csv", &text, nan_ok));
        assert_eq!(x.as_ref().err().map(|e| e.to_string()), y.as_ref().err().map(|e| e.to_string()), "{text}");
    }
}
