/*
 * contracts.h - range contracts written beside the functions they bound.
 *
 * A firmware header states what each function accepts and guarantees with these macros,
 * placed between the prototype and its semicolon:
 *
 *     int32_t angle_normalize(int32_t theta)
 *       REQUIRES(...)
 *       ENSURES(0 <= RESULT && RESULT < K_ANGLE_TURN);
 *
 * Under CBMC (the proofs build with -DIQP_CBMC) they become __CPROVER_requires /
 * __CPROVER_ensures / __CPROVER_assigns, checked with --enforce-contract and used with
 * --replace-call-with-contract.  For Frama-C, tools/gen_acsl.py rewrites the same clauses
 * into ACSL (requires/ensures/assigns); the range names inside them come from the
 * generated ranges.h, so both tools read one source of ranges.  For every compiler they
 * vanish.
 *
 * Modules include "ranges.h" (generated per configuration) for the range names.
 *
 * ENSURES_BITS marks a guarantee that is a bit-level fact about 64-bit integer arithmetic
 * (the range of a digit-by-digit square root) that CBMC proves in its function's own
 * enforcement proof but WP cannot derive (no loop invariant of the digit method is within
 * its reach).  In ACSL it is named cbmc_bitprecise, and WP takes it as a hypothesis instead
 * of a goal; proofs/tools/check_proofs.py checks that every such function has its CBMC proof
 * and prove.py that the proof passed in the same run.
 *
 * ENSURES_WP is the converse: a guarantee in nonlinear integer arithmetic (a product of two
 * 32-bit values compared with another) that WP proves, with its provers' nonlinear
 * arithmetic, and that CBMC's bit-blasted multipliers do not reach in minutes (the minors'
 * guard of cov.h: 200 s without a verdict for one pair, 2026-12-22).  For CBMC it vanishes:
 * CBMC neither checks nor assumes it, so no CBMC verdict rests on it.  In ACSL it is named
 * wp_nonlinear and is a goal; proofs/tools/check_proofs.py fails if such a function is in no
 * WP analysis of proofs/frama-c/run_framac.py.
 *
 * Only C expressions that mean the same in C, CBMC and ACSL belong inside: comparisons,
 * &&, ||, !, arithmetic that cannot overflow (widen with (int64_t) where needed), the
 * helpers below.  Implication is written with IMPLIES(a, b).
 */
#ifndef IQP_CONTRACTS_H
#define IQP_CONTRACTS_H

#if defined(IQP_CBMC)
#define REQUIRES(...) __CPROVER_requires(__VA_ARGS__)
#define ENSURES(...) __CPROVER_ensures(__VA_ARGS__)
#define ENSURES_BITS(...) __CPROVER_ensures(__VA_ARGS__)
#define ENSURES_WP(...)
#define ASSIGNS(...) __CPROVER_assigns(__VA_ARGS__)
/* a loop's contract, between its header and its body (proofs with LOOP_CONTRACTS) */
#define LOOP_ASSIGNS(...) __CPROVER_assigns(__VA_ARGS__)
#define LOOP_INVARIANT(...) __CPROVER_loop_invariant(__VA_ARGS__)
#define LOOP_DECREASES(...) __CPROVER_decreases(__VA_ARGS__)
#define RESULT __CPROVER_return_value
#define OLD(x) __CPROVER_old(x)
/* p points to one valid, separate object of its type */
#define VALID(p) __CPROVER_is_fresh((p), sizeof(*(p)))
#define VALID_ARRAY(p, n) __CPROVER_is_fresh((p), sizeof(*(p)) * (n))
#define ASSERT(cond, msg) __CPROVER_assert((cond), msg)
#else
#define REQUIRES(...)
#define ENSURES(...)
#define ENSURES_BITS(...)
#define ENSURES_WP(...)
#define ASSIGNS(...)
#define LOOP_ASSIGNS(...)
#define LOOP_INVARIANT(...)
#define LOOP_DECREASES(...)
#define ASSERT(cond, msg) ((void)0)
#endif

/* A reachability goal of the proof of `fn` (proofs/README.md, "Vacuity and coverage"): in the
 * property run of a proof (-DIQP_REACH_GOALS) an assertion that must FAIL, i.e. the point is
 * reached for some input.  Placed at the end of each branch that calls a replaced contract,
 * it shows that the contract's postcondition is satisfiable there; run_cbmc.py requires every
 * goal of the function under proof to be reached and ignores the goals of other functions.
 * Nothing for compilers, Frama-C and the coverage runs. */
#if defined(IQP_CBMC) && defined(IQP_REACH_GOALS)
#define REACHED(fn, what) __CPROVER_assert(0, "iqp-reachability: " #fn ": " what)
#else
#define REACHED(fn, what) ((void)0)
#endif

/* Helpers usable inside contract clauses (plain C expressions). */
#define IMPLIES(a, b) (!(a) || (b))
/* v lies in the range NAME of ranges.toml (NAME_MIN <= v <= NAME_MAX). */
#define IN_RANGE(NAME, v) ((NAME##_MIN) <= (v) && (v) <= (NAME##_MAX))
/* v lies in [lo, hi]. */
#define IN(lo, v, hi) ((lo) <= (v) && (v) <= (hi))
/* |v| <= m, written without negating v (which could overflow). */
#define ABS_LE(v, m) (-(m) <= (v) && (v) <= (m))

#endif /* IQP_CONTRACTS_H */
