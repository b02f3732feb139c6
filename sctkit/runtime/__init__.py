"""The runtime: what compiled templates mean (§2.2, §2.4.5, §2.5, §2.6), without a simulator."""
