"""Identify damper parameters from data: a data-sheet table (``steady``) or dyno records
(``shockenv fit``: ``io``, ``preprocess``, ``spec``, ``engine``, ``report``)."""
