//! A campaign run in shards and merged ([`CampaignReport::merge`]) is the campaign run at once,
//! case for case, and writes the same files; its report reads back from JSON as it was
//! written, non-finite margins included; shards of different campaigns, with a gap or an
//! overlap, are refused.

use ava_control::app::campaign_report::write_campaign;
use ava_control::app::output::OutputDir;
use ava_control::verification::campaign::{self, CampaignReport, Family, MergeError, Sampler};
use ava_control::verification::{CheckOptions, Fault};
use std::path::{Path, PathBuf};

fn sampler() -> Sampler {
    Sampler::new(
        Family::Constant {
            dof_min: 1,
            dof_max: 2,
            max_condition: 100.0,
        },
        None,
    )
    .unwrap()
}

/// Cases `first..first + cases` of seed 7 with a short budget, on `fault`'s wrong loop.
fn shard(first: u64, cases: u64, fault: Option<Fault>) -> CampaignReport {
    let options = CheckOptions {
        max_time: 20.0,
        ..CheckOptions::default()
    };
    campaign::run(&sampler(), 7, first, cases, fault, &options, &|_, _| {}).unwrap()
}

fn without_time(mut r: CampaignReport) -> CampaignReport {
    r.elapsed = 0.0;
    r
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ava-merge-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn write(dir: &Path, r: &CampaignReport) {
    let staged = OutputDir::prepare(dir, "campaign", false).unwrap();
    write_campaign(&staged, &sampler(), r).unwrap();
    staged.commit().unwrap();
}

/// The files of an output folder with their text, the folder's own path written `DIR`;
/// `report.md`'s wall-time line and `report.json`'s `elapsed` dropped (the only fields a
/// merge may change).
fn files(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let name = p.strip_prefix(dir).unwrap().display().to_string();
            let text = std::fs::read_to_string(&p)
                .unwrap()
                .replace(&dir.display().to_string(), "DIR");
            let text: String = text
                .lines()
                .filter(|l| !l.starts_with("- wall time:") && !l.contains("\"elapsed\""))
                .map(|l| format!("{l}\n"))
                .collect();
            out.push((name, text));
        }
    }
    out.sort();
    out
}

#[test]
fn shards_merged_are_the_campaign_run_at_once() {
    // A wrong loop, so that cases are flagged and margins reach −∞ or large negatives.
    let fault = Fault::from_name("e-rho-one");
    let whole = shard(0, 16, fault);
    let parts = vec![shard(9, 7, fault), shard(0, 4, fault), shard(4, 5, fault)];
    // The wall times add in index order.
    let elapsed = parts[1].elapsed + parts[2].elapsed + parts[0].elapsed;
    let merged = CampaignReport::merge(parts).unwrap();
    assert_eq!(merged.elapsed, elapsed);
    assert!(whole.flagged_total > 0, "the wrong loop flags no case");
    assert_eq!(without_time(merged.clone()), without_time(whole.clone()));

    let (a, b) = (scratch("whole"), scratch("merged"));
    write(&a, &whole);
    write(&b, &merged);
    let (fa, fb) = (files(&a), files(&b));
    assert!(fa.iter().any(|(n, _)| n.starts_with("cases/")), "{fa:?}");
    assert!(fa.iter().any(|(n, _)| n == "convergence.svg"));
    assert_eq!(fa, fb);
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

#[test]
fn a_report_reads_back_as_written() {
    let mut r = shard(0, 3, Fault::from_name("e-sigma-one"));
    // The non-finite values a report can hold: JSON's null would lose them.
    r.obligations[0].worst_margin = f64::NEG_INFINITY;
    r.obligations[1].worst_margin = f64::INFINITY;
    let text = serde_json::to_string_pretty(&r).unwrap();
    assert!(text.contains("\"-inf\"") && !text.contains("null,\n      \"worst_case"));
    // Bit for bit: serde_json's `float_roundtrip` parses the shortest representation it
    // writes back to the same double (without it, 3.5206950292201553e-9 read back one ulp off).
    let back: CampaignReport = serde_json::from_str(&text).unwrap();
    assert_eq!(back, r);
    assert_eq!(back.fault.as_deref(), Some("e-sigma-one"));

    let foreign = text.replace("\"e-sigma-one\"", "\"no-such-loop\"");
    let e = serde_json::from_str::<CampaignReport>(&foreign).unwrap_err();
    assert!(
        e.to_string().contains("unknown wrong loop `no-such-loop`"),
        "{e}"
    );
}

#[test]
fn shards_of_other_campaigns_gaps_and_overlaps_are_refused() {
    let (a, b) = (shard(0, 2, None), shard(2, 2, None));
    assert_eq!(CampaignReport::merge(Vec::new()), Err(MergeError::Empty));
    let gap = CampaignReport::merge(vec![a.clone(), shard(3, 1, None)]).unwrap_err();
    assert_eq!(gap, MergeError::NotConsecutive { end: 2, next: 3 });
    assert!(gap.to_string().contains("gap"), "{gap}");
    let overlap = CampaignReport::merge(vec![a.clone(), shard(1, 2, None)]).unwrap_err();
    assert_eq!(overlap, MergeError::NotConsecutive { end: 2, next: 1 });
    assert!(overlap.to_string().contains("overlap"), "{overlap}");

    let mut other_seed = b.clone();
    other_seed.seed = 8;
    assert!(matches!(
        CampaignReport::merge(vec![a.clone(), other_seed]),
        Err(MergeError::Differ { field: "seed", .. })
    ));
    let mut other_fault = b.clone();
    other_fault.fault = Some("m-low".into());
    assert!(matches!(
        CampaignReport::merge(vec![a.clone(), other_fault]),
        Err(MergeError::Differ { field: "fault", .. })
    ));
    let mut other_list = b.clone();
    other_list.obligations.swap(0, 1);
    assert_eq!(
        CampaignReport::merge(vec![a.clone(), other_list]),
        Err(MergeError::Obligations { first: 2 })
    );
    let mut edited = b.clone();
    edited.passed += 1;
    assert_eq!(
        CampaignReport::merge(vec![a.clone(), edited]),
        Err(MergeError::Counts { first: 2 })
    );
    let mut far = a.clone();
    far.first = u64::MAX;
    assert_eq!(
        CampaignReport::merge(vec![far]),
        Err(MergeError::Counts { first: u64::MAX })
    );
    assert!(CampaignReport::merge(vec![b, a]).is_ok());
}

#[test]
fn a_report_is_not_written_with_the_sampler_of_another_family() {
    let r = shard(0, 1, None);
    let other = Sampler::new(
        Family::Trees {
            dof_min: 1,
            dof_max: 2,
        },
        None,
    )
    .unwrap();
    let dir = scratch("family");
    let staged = OutputDir::prepare(&dir, "campaign", false).unwrap();
    let e = write_campaign(&staged, &other, &r).unwrap_err();
    assert_eq!(e.kind, std::io::ErrorKind::InvalidInput);
    assert!(e.message.contains("another campaign"), "{e}");
}
