"""Terminal output (rich): the live timeline and the end-of-run summary. Only the CLI imports it."""
