//! Paper Table 2: natural frequencies at Omega = 0 (spec section 6).

use whirl_validation::paper;

/// whirl's eigenvalues equal the closed form of spec section 4 to 1e-9 relative.
#[test]
fn table2_equals_closed_form() {
    let ours = paper::table2().unwrap();
    let exact = paper::table2_closed_form();
    assert_eq!(ours.len(), 5);
    for (o, e) in ours.iter().zip(exact) {
        assert!((o - e).abs() <= 1e-9 * e, "{o} vs closed form {e}");
    }
}

/// ... and the paper's printed "exact" and QR columns to their six decimals; the MATLAB column
/// differs in the fourth or fifth digit (not a whirl error: the paper's own MATLAB run).
#[test]
fn table2_matches_printed_digits() {
    let ours = paper::table2().unwrap();
    let printed = paper::printed_table2();
    let col = |name: &str| printed.columns.iter().position(|c| c == name).unwrap();
    for (i, (label, row)) in printed.rows.iter().enumerate() {
        for c in ["exact", "jacobi", "qr"] {
            let p = row[col(c)];
            assert!(
                (ours[i] - p).abs() <= 0.5e-6 + 1e-12,
                "{label} {c}: whirl {} vs printed {p}",
                ours[i]
            );
        }
        let matlab = row[col("matlab")];
        assert!(
            (ours[i] - matlab).abs() > 1e-3,
            "{label}: the MATLAB column is expected to differ"
        );
    }
}
