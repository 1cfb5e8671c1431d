"""The run pipeline: a scenario loaded and validated (:mod:`.scenario`), its parts built and run by the
sampled-data loop (:mod:`.loop`, :mod:`.sensors`, :mod:`.references`, :mod:`.disturbance`), the run
finished and written (:mod:`.runner`), with its stop flag (:mod:`.stopping`) and progress (:mod:`.progress`)."""
