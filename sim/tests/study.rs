//! `grains study accuracy --case collision`: the study runs, writes its table and figure, and
//! its sweeps show the error falling as the cost rises (ch2 §8).

use std::process::Command;

#[test]
fn collision_accuracy_study_error_falls_with_cost() {
    let out = std::env::temp_dir().join(format!("grains-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_grains"))
        .args(["study", "accuracy", "--case", "collision", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    println!("{}", String::from_utf8_lossy(&o.stdout));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("accuracy_collision.png").exists());
    // The Parquet table, written by the recorder's converter (magic at both ends).
    let pq = std::fs::read(out.join("accuracy_collision.parquet")).unwrap();
    assert!(pq.len() > 8 && &pq[..4] == b"PAR1" && &pq[pq.len() - 4..] == b"PAR1");
    let csv = std::fs::read_to_string(out.join("accuracy_collision.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let sweep = |name: &str| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r[0] == name)
            .map(|r| (r[4].parse().unwrap(), r[3].parse().unwrap()))
            .collect()
    };
    // Stiffness at fixed physical cohesion: every stiffer point is more accurate and costlier.
    let st = sweep("stiffness");
    assert_eq!(st.len(), 5);
    for w in st.windows(2) {
        assert!(w[1].0 >= w[0].0 && w[1].1 < w[0].1, "{w:?}");
    }
    // Steps per contact: the finest point is at least 10x more accurate than the coarsest.
    let spc = sweep("steps_per_contact");
    assert!(spc.last().unwrap().1 * 10.0 < spc[0].1, "{spc:?}");
    assert!(rows.iter().any(|r| r[6] == "1"), "a Pareto front is marked");
}
