//! Criterion benches of the scaling family: per compiled member, one evaluation of all six
//! quantities, generated vs generic (and phyz-rigid CRBA + RNEA on the open chains), on the same
//! seeded states. `cargo bench -p mbs-bench [--features full-scaling]`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use mbs_bench::generated::GENERATED;
use mbs_bench::states::DEFAULT_SEED;

fn scaling(c: &mut Criterion) {
    for member in GENERATED {
        let family = member.family;
        let n = member.links;
        let mut group = c.benchmark_group(format!("evaluate/{}", family.name()));
        let spec = family.spec(n);
        let Ok(model) = mbs_spec::parse_str(&spec, "family.toml") else {
            eprintln!("skipping {}: spec does not validate", family.model_name(n));
            continue;
        };
        let mut generated = (member.evaluator)(DEFAULT_SEED, 64);
        let mut i = 0usize;
        group.bench_function(BenchmarkId::new("generated", n), |b| {
            b.iter(|| {
                i += 1;
                generated(i)
            })
        });
        if let Ok(mut generic) = mbs_bench::generic_evaluator(&model, DEFAULT_SEED, 64) {
            group.bench_function(BenchmarkId::new("generic", n), |b| {
                b.iter(|| {
                    i += 1;
                    generic(i)
                })
            });
        }
        if let Ok(mut peer) = mbs_bench::peer_evaluator(family, n, DEFAULT_SEED, 64) {
            group.bench_function(BenchmarkId::new("phyz-rigid", n), |b| {
                b.iter(|| {
                    i += 1;
                    peer(i)
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, scaling);
criterion_main!(benches);
