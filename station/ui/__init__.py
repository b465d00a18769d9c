"""The Textual bench app. The only package of the station that imports Textual."""
