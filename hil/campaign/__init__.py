"""Monte Carlo campaigns: many complete landings from a gate with the ROM ground loads, their load
statistics, and full-order re-runs of the worst (spec -> landing -> execute -> statistics -> report)."""
