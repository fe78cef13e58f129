"""The exact reference twin of the firmware (mpmath), and the bit-exact IQ model."""
