"""The line above the cell: orders, the PackML state machine, supply and bins, and the plant-floor
adapters (OPC UA) over one :class:`cell.cell.Cell` (see ``docs/line.md``)."""
