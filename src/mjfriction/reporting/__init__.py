"""What the testbed writes for people: the full report of every paper (:mod:`.report`), the tables' CSV and
Markdown (:mod:`.tables`), the schema page (:mod:`.schema_doc`)."""
