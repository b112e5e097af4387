"""The run folder's outputs: writers with triggers (``writers``, ``reports``), the files
they write (``files``) and when they act (``triggers``)."""
