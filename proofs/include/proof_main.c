/* The entry point of every proof: the harness, then an assertion that must FAIL.  If the
 * end of the harness is reachable, the contract's assumptions are satisfiable and the
 * function under proof runs to completion for some input; if CBMC proves the assertion,
 * nothing is reachable and the proof is vacuous (tools/run_cbmc.py). */
void harness(void);
void proof_main(void);

void proof_main(void)
{
    harness();
    __CPROVER_assert(0, "iqp-reachability: the harness completes");
}
