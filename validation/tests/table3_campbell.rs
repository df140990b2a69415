use whirl_validation::paper;

#[test]
fn table3_own_code_to_printed_digits() {
    let printed = paper::printed_table3();
    let speeds: Vec<f64> = printed.rows.iter().map(|r| r.0.parse().unwrap()).collect();
    let ours = paper::table3(&speeds).unwrap();
    for ((label, row), f) in printed.rows.iter().zip(&ours) {
        for (k, (p, o)) in row.iter().zip(f).enumerate() {
            let rel = (o - p).abs() / p;
            println!(
                "{label} rpm {}: paper {p} whirl {o:.7} rel {rel:.2e}",
                printed.columns[k]
            );
        }
    }
}
