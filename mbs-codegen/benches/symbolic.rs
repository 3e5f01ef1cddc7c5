//! Criterion benchmarks of the symbolic engine on DAGs of about 10^5 nodes: differentiation
//! (fresh memo each run), CSE into a `Program`, and token emission. Inputs come from a seeded
//! generator, so runs are reproducible.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use mbs_codegen::symbolic::{Arena, ExprId, Program, SymbolId};
use std::hint::black_box;

/// Deterministic 64-bit linear congruential generator (Knuth's MMIX constants); enough for
/// picking operators and operands, and free of dependencies.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
}

/// A random DAG of at least `nodes` nodes over 20 symbols; operands are drawn from the last
/// 500 results, so the DAG is deep (thousands of levels) and widely shared.
fn random_dag(nodes: usize) -> (Arena, Vec<SymbolId>, Vec<ExprId>) {
    let mut a = Arena::new();
    let syms: Vec<SymbolId> = (0..20).map(|i| a.symbol(&format!("q{i}"))).collect();
    let mut pool: Vec<ExprId> = syms.iter().map(|s| a.var(*s)).collect();
    let mut rng = Lcg(0x5eed);
    while a.len() < nodes {
        let pick = |rng: &mut Lcg, pool: &[ExprId]| {
            let w = pool.len().min(500);
            pool[pool.len() - 1 - (rng.next() as usize % w)]
        };
        let (p, q) = (pick(&mut rng, &pool), pick(&mut rng, &pool));
        let e = match rng.next() % 10 {
            0..=2 => a.add(p, q),
            3 => a.sub(p, q),
            4..=6 => a.mul(p, q),
            7 => a.sin(p),
            8 => a.cos(p),
            _ => {
                let c = a.num((rng.next() % 7) as f64 + 0.5);
                a.mul(c, p)
            }
        };
        pool.push(e);
    }
    let outputs = pool[pool.len() - 50..].to_vec();
    (a, syms, outputs)
}

fn benches(c: &mut Criterion) {
    // MBS_BENCH_NODES overrides the size (e.g. for a quick check).
    let nodes = std::env::var("MBS_BENCH_NODES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let t = std::time::Instant::now();
    let (arena, syms, outputs) = random_dag(nodes);
    eprintln!("built {} nodes in {:?}", arena.len(), t.elapsed());
    let t = std::time::Instant::now();
    let input = arena.dag_size(&outputs);
    let mut probe = arena.clone();
    let before = probe.len();
    let d: Vec<ExprId> = outputs.iter().map(|e| probe.diff(*e, syms[0])).collect();
    eprintln!(
        "input DAG {input} nodes (arena {before}); d/dq0 of 50 outputs added {} nodes",
        probe.len() - before
    );
    eprintln!("diff took {:?}", t.elapsed());
    let t = std::time::Instant::now();
    let p = Program::new(&probe, &d);
    eprintln!("CSE took {:?}", t.elapsed());
    eprintln!(
        "CSE of the derivatives: {} temporaries; before {}; after {}",
        p.temp_count(),
        p.op_counts_before(),
        p.op_counts_after()
    );

    let mut g = c.benchmark_group("symbolic_1e5");
    g.sample_size(10);
    g.bench_function("diff_50_outputs_wrt_q0", |b| {
        b.iter_batched(
            || arena.clone(),
            |mut a| {
                for e in &outputs {
                    black_box(a.diff(*e, syms[0]));
                }
                a
            },
            BatchSize::LargeInput,
        );
    });
    g.bench_function("cse_program_new", |b| {
        b.iter(|| black_box(Program::new(&arena, &outputs)));
    });
    let program = Program::new(&arena, &outputs);
    g.bench_function("emit_tokens", |b| {
        b.iter(|| {
            black_box(
                program
                    .to_tokens(
                        &arena,
                        &|s| {
                            let i = s.index();
                            quote::quote!(q[#i])
                        },
                        &|i, e| quote::quote!(out[#i] = #e;),
                    )
                    .unwrap(),
            )
        });
    });
    g.finish();
}

criterion_group!(symbolic, benches);
criterion_main!(symbolic);
