"""Presentation of the model's and fits' results, apart from computation: text and JSON reports
(`fit_report`, `table3_report`), matplotlib figures (`figures`, `fit_figures`,
`online_figures`), and writing output files whole or not at all (`atomic`)."""
