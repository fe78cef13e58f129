/*
 * wp_lemmas.c - the arithmetic meaning of C's shifts by a constant, for WP's provers; each
 * lemma is proven here (analysis frama-c/wp-lemmas) and used by the other WP analyses.
 *
 * WP models `x >> n` and `x << n` on mathematical integers as the functions lsr and lsl with
 * a few axioms (lsr x 1 = x / 2, lsr (lsr x p) q = lsr x (p + q), ...): enough to compute a
 * shift of a constant, not enough for an SMT solver to see that x >> 33 is x / 2^33 (that
 * takes induction).  For a constant k it is a rewriting: WP's bit-shift strategy
 * (-wp-auto wp:bitshift) proves each lemma below, and the provers then use them by
 * instantiation wherever a shift by that constant occurs (a symbolic Q format becomes one by
 * the case splits of the annotations in iqmath.c).  k covers every shift the IQ layer can
 * make: 1..63 right (64-bit values), 1..31 left (a Q format, or 32 - q).
 */

/*@
  lemma lsr_1: \forall integer x; 0 <= x ==> (x >> 1) == x / 2;
  lemma lsr_2: \forall integer x; 0 <= x ==> (x >> 2) == x / 4;
  lemma lsr_3: \forall integer x; 0 <= x ==> (x >> 3) == x / 8;
  lemma lsr_4: \forall integer x; 0 <= x ==> (x >> 4) == x / 16;
  lemma lsr_5: \forall integer x; 0 <= x ==> (x >> 5) == x / 32;
  lemma lsr_6: \forall integer x; 0 <= x ==> (x >> 6) == x / 64;
  lemma lsr_7: \forall integer x; 0 <= x ==> (x >> 7) == x / 128;
  lemma lsr_8: \forall integer x; 0 <= x ==> (x >> 8) == x / 256;
  lemma lsr_9: \forall integer x; 0 <= x ==> (x >> 9) == x / 512;
  lemma lsr_10: \forall integer x; 0 <= x ==> (x >> 10) == x / 1024;
  lemma lsr_11: \forall integer x; 0 <= x ==> (x >> 11) == x / 2048;
  lemma lsr_12: \forall integer x; 0 <= x ==> (x >> 12) == x / 4096;
  lemma lsr_13: \forall integer x; 0 <= x ==> (x >> 13) == x / 8192;
  lemma lsr_14: \forall integer x; 0 <= x ==> (x >> 14) == x / 16384;
  lemma lsr_15: \forall integer x; 0 <= x ==> (x >> 15) == x / 32768;
  lemma lsr_16: \forall integer x; 0 <= x ==> (x >> 16) == x / 65536;
  lemma lsr_17: \forall integer x; 0 <= x ==> (x >> 17) == x / 131072;
  lemma lsr_18: \forall integer x; 0 <= x ==> (x >> 18) == x / 262144;
  lemma lsr_19: \forall integer x; 0 <= x ==> (x >> 19) == x / 524288;
  lemma lsr_20: \forall integer x; 0 <= x ==> (x >> 20) == x / 1048576;
  lemma lsr_21: \forall integer x; 0 <= x ==> (x >> 21) == x / 2097152;
  lemma lsr_22: \forall integer x; 0 <= x ==> (x >> 22) == x / 4194304;
  lemma lsr_23: \forall integer x; 0 <= x ==> (x >> 23) == x / 8388608;
  lemma lsr_24: \forall integer x; 0 <= x ==> (x >> 24) == x / 16777216;
  lemma lsr_25: \forall integer x; 0 <= x ==> (x >> 25) == x / 33554432;
  lemma lsr_26: \forall integer x; 0 <= x ==> (x >> 26) == x / 67108864;
  lemma lsr_27: \forall integer x; 0 <= x ==> (x >> 27) == x / 134217728;
  lemma lsr_28: \forall integer x; 0 <= x ==> (x >> 28) == x / 268435456;
  lemma lsr_29: \forall integer x; 0 <= x ==> (x >> 29) == x / 536870912;
  lemma lsr_30: \forall integer x; 0 <= x ==> (x >> 30) == x / 1073741824;
  lemma lsr_31: \forall integer x; 0 <= x ==> (x >> 31) == x / 2147483648;
  lemma lsr_32: \forall integer x; 0 <= x ==> (x >> 32) == x / 4294967296;
  lemma lsr_33: \forall integer x; 0 <= x ==> (x >> 33) == x / 8589934592;
  lemma lsr_34: \forall integer x; 0 <= x ==> (x >> 34) == x / 17179869184;
  lemma lsr_35: \forall integer x; 0 <= x ==> (x >> 35) == x / 34359738368;
  lemma lsr_36: \forall integer x; 0 <= x ==> (x >> 36) == x / 68719476736;
  lemma lsr_37: \forall integer x; 0 <= x ==> (x >> 37) == x / 137438953472;
  lemma lsr_38: \forall integer x; 0 <= x ==> (x >> 38) == x / 274877906944;
  lemma lsr_39: \forall integer x; 0 <= x ==> (x >> 39) == x / 549755813888;
  lemma lsr_40: \forall integer x; 0 <= x ==> (x >> 40) == x / 1099511627776;
  lemma lsr_41: \forall integer x; 0 <= x ==> (x >> 41) == x / 2199023255552;
  lemma lsr_42: \forall integer x; 0 <= x ==> (x >> 42) == x / 4398046511104;
  lemma lsr_43: \forall integer x; 0 <= x ==> (x >> 43) == x / 8796093022208;
  lemma lsr_44: \forall integer x; 0 <= x ==> (x >> 44) == x / 17592186044416;
  lemma lsr_45: \forall integer x; 0 <= x ==> (x >> 45) == x / 35184372088832;
  lemma lsr_46: \forall integer x; 0 <= x ==> (x >> 46) == x / 70368744177664;
  lemma lsr_47: \forall integer x; 0 <= x ==> (x >> 47) == x / 140737488355328;
  lemma lsr_48: \forall integer x; 0 <= x ==> (x >> 48) == x / 281474976710656;
  lemma lsr_49: \forall integer x; 0 <= x ==> (x >> 49) == x / 562949953421312;
  lemma lsr_50: \forall integer x; 0 <= x ==> (x >> 50) == x / 1125899906842624;
  lemma lsr_51: \forall integer x; 0 <= x ==> (x >> 51) == x / 2251799813685248;
  lemma lsr_52: \forall integer x; 0 <= x ==> (x >> 52) == x / 4503599627370496;
  lemma lsr_53: \forall integer x; 0 <= x ==> (x >> 53) == x / 9007199254740992;
  lemma lsr_54: \forall integer x; 0 <= x ==> (x >> 54) == x / 18014398509481984;
  lemma lsr_55: \forall integer x; 0 <= x ==> (x >> 55) == x / 36028797018963968;
  lemma lsr_56: \forall integer x; 0 <= x ==> (x >> 56) == x / 72057594037927936;
  lemma lsr_57: \forall integer x; 0 <= x ==> (x >> 57) == x / 144115188075855872;
  lemma lsr_58: \forall integer x; 0 <= x ==> (x >> 58) == x / 288230376151711744;
  lemma lsr_59: \forall integer x; 0 <= x ==> (x >> 59) == x / 576460752303423488;
  lemma lsr_60: \forall integer x; 0 <= x ==> (x >> 60) == x / 1152921504606846976;
  lemma lsr_61: \forall integer x; 0 <= x ==> (x >> 61) == x / 2305843009213693952;
  lemma lsr_62: \forall integer x; 0 <= x ==> (x >> 62) == x / 4611686018427387904;
  lemma lsr_63: \forall integer x; 0 <= x ==> (x >> 63) == x / 9223372036854775808;
  lemma lsl_1: \forall integer x; (x << 1) == x * 2;
  lemma lsl_2: \forall integer x; (x << 2) == x * 4;
  lemma lsl_3: \forall integer x; (x << 3) == x * 8;
  lemma lsl_4: \forall integer x; (x << 4) == x * 16;
  lemma lsl_5: \forall integer x; (x << 5) == x * 32;
  lemma lsl_6: \forall integer x; (x << 6) == x * 64;
  lemma lsl_7: \forall integer x; (x << 7) == x * 128;
  lemma lsl_8: \forall integer x; (x << 8) == x * 256;
  lemma lsl_9: \forall integer x; (x << 9) == x * 512;
  lemma lsl_10: \forall integer x; (x << 10) == x * 1024;
  lemma lsl_11: \forall integer x; (x << 11) == x * 2048;
  lemma lsl_12: \forall integer x; (x << 12) == x * 4096;
  lemma lsl_13: \forall integer x; (x << 13) == x * 8192;
  lemma lsl_14: \forall integer x; (x << 14) == x * 16384;
  lemma lsl_15: \forall integer x; (x << 15) == x * 32768;
  lemma lsl_16: \forall integer x; (x << 16) == x * 65536;
  lemma lsl_17: \forall integer x; (x << 17) == x * 131072;
  lemma lsl_18: \forall integer x; (x << 18) == x * 262144;
  lemma lsl_19: \forall integer x; (x << 19) == x * 524288;
  lemma lsl_20: \forall integer x; (x << 20) == x * 1048576;
  lemma lsl_21: \forall integer x; (x << 21) == x * 2097152;
  lemma lsl_22: \forall integer x; (x << 22) == x * 4194304;
  lemma lsl_23: \forall integer x; (x << 23) == x * 8388608;
  lemma lsl_24: \forall integer x; (x << 24) == x * 16777216;
  lemma lsl_25: \forall integer x; (x << 25) == x * 33554432;
  lemma lsl_26: \forall integer x; (x << 26) == x * 67108864;
  lemma lsl_27: \forall integer x; (x << 27) == x * 134217728;
  lemma lsl_28: \forall integer x; (x << 28) == x * 268435456;
  lemma lsl_29: \forall integer x; (x << 29) == x * 536870912;
  lemma lsl_30: \forall integer x; (x << 30) == x * 1073741824;
  lemma lsl_31: \forall integer x; (x << 31) == x * 2147483648;
*/

/* Consecutive powers of two (the bound of the CORDIC phase accumulator, iqmath.c); proven by
 * enumerating n (WP's range strategy) and computing each side. */
/*@ lemma lsl_1_succ: \forall integer n; 0 <= n <= 62 ==> (1 << (n + 1)) == 2 * (1 << n); */

/* The mask of the distance into a quadrant (iqmath.c, sin_of_phase) bounds what it keeps. */
/*@ lemma land_quarter: \forall integer x; 0 <= x ==>
      (4611686018427387903 & x) <= 4611686018427387903; */
