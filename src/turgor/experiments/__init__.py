"""The paper's experiments: each writes its data (CSV), figure (PNG) and the numbers it
measured (``results.json``) into a folder. ``turgor figure NAME --out DIR`` runs one."""
