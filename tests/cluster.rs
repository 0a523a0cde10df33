//! A real SLURM cluster on this machine (scripts/cluster/slurm_local.sh): the README's array
//! job and GNU parallel give the same records and report as one machine. It needs root and
//! SLURM (`sbatch`); without them the test says it is skipped and passes.

use std::process::Command;

fn have(program: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {program}")]).output().is_ok_and(|o| o.status.success())
}

#[test]
fn a_slurm_array_job_and_gnu_parallel_give_the_single_machine_report() {
    let root = Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !(root && have("sbatch") && have("slurmctld") && have("slurmd") && have("munged") && have("parallel")) {
        eprintln!(
            "skipped: needs root and SLURM (sbatch, slurmctld, slurmd, munged) and GNU parallel; scripts/cluster/slurm_local.sh installs them on Debian"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/cluster/slurm_local.sh"))
        .arg(dir.path().join("cluster"))
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("slurm against single: 16 records (identical apart from timing), tables.md identical apart from latency"),
        "{text}"
    );
    assert!(
        text.contains("parallel against single: 16 records (identical apart from timing), tables.md identical apart from latency"),
        "{text}"
    );
    assert!(text.contains("array task 1: ") && text.contains("array task 2: "), "{text}");
}
