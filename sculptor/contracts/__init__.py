"""Contracts shared by the runtime, the recorder and the backends, below all three.

What one side hands the other, as plain types and protocols (docs/contracts.md):

- ``events``: :class:`~sculptor.contracts.events.Event`, what happened at a board or in a run;
- ``backend``: the ``Backend`` protocol and the readings it returns;
- ``switching``: the engines, and the scopes an engine switch may name;
- ``ticks``: the tick record's one field list (standard library only, for
  the recorder's writer process) and what is derived from it;
- ``blocks``: ``TickBlock``, one rate-group tick packed;
- ``sink``: the ``Sink`` protocol that takes tick blocks and events.

Modules here import nothing of sculptor but each other (and the runtime
graph, for types only), so every package above may import them and imports
only point down (tests/test_imports.py).
"""
