"""Studies: many engagements flown through the one engine.

* :mod:`~smigc.studies.batch`: a list of scenarios flown as one batch (threads);
* :mod:`~smigc.studies.dispersions`: the distributions a campaign draws its members from;
* :mod:`~smigc.studies.montecarlo`: a campaign in chunks, resumable, on threads or Dask;
* :mod:`~smigc.studies.envelope`: capture maps over a grid of initial geometries.
"""
